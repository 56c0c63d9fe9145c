split: val_mini  # or the path of an episode file (*.json.gz): eval.split=my_episodes.json.gz
num_envs: 8
num_episodes: null  # null: the whole split
macro_steps: 25
max_steps: 500
success_rule: geodesic  # geodesic | semexp_circle | habitat (docs/benchmark.md)
spl_distance: region  # region | object (SemExp's code: region + 1 m)
replan: lazy  # lazy | always (the reference planner)
compile: false  # torch.compile the renderer
video: false  # write an mp4 of the first episode (frames, map, goal)
