split: test  # the held-out split: 25 houses never used in development
num_envs: 16
num_episodes: null  # null: the whole split
macro_steps: 25
max_steps: 500
success_rule: geodesic  # geodesic | semexp_circle | habitat (docs/benchmark.md)
spl_distance: region  # region | object (SemExp's code: region + 1 m)
replan: lazy  # lazy | always (the reference planner)
compile: true  # torch.compile the renderer (4x faster rendering after ~20 s of compiling)
video: false  # write an mp4 of the first episode (frames, map, goal)
