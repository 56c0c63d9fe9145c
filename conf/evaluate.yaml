# recipes/evaluate.py: one evaluation run. Override a group (policy=corner,
# enhance=no_untrap, eval=val, mapping=m480, detector=noisy) or a field (eval.num_envs=16).
defaults:
  - detector: gt
  - mapping: m240
  - policy: frontier
  - enhance: all
  - eval: val_mini
  - _self_
  - override hydra/job_logging: stdout  # no evaluate.log in the working directory

seed: 0
out_dir: outputs/eval/${eval.split}-${policy.name}-${detector.name}-${mapping.name}-${enhance.name}
progress: true
threads: 2  # torch CPU threads; use 1 when other jobs share the cores

hydra:
  run:
    dir: .
  output_subdir: null
