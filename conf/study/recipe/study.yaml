# recipes/study.py (the tables live in ../table/, not a hydra group): the seed paper's tables, each a file of conf/study/table/, run as hydra
# multirun jobs. `table=<name>` or `table=all`; `status=true` lists each row's state;
# `report=true` writes the tables from what is on disk. docs/study.md has the details.
defaults:
  - _self_
  - override hydra/launcher: joblib
  - override hydra/job_logging: stdout

table: ???  # a file of conf/study/table/ (perception, policy, testtime, frontier, ppo_clip, height_map, multifloor) or all
table_dir: null  # null: conf/study/table/; another folder of table files (e.g. your own)
split: null  # null: each table's split (test; multifloor_val for the multi-floor table); e.g. val_mini for a quick run
episodes: null  # eval.num_episodes of every evaluation (null: the whole split)
eval_overrides: []  # added to every evaluation, e.g. [eval.num_envs=4]
train_overrides: []  # added to every training, e.g. [train.workers=2]
train_frames: null  # PPO budget of RL rows (null: each table's train_frames; the paper-scale 160000 on a GPU)
rl_seeds: [0, 1, 2]  # seeds of each RL row's evaluations, pooled per episode
threads: 1  # torch threads per job
out_root: outputs/study
results_doc: docs/results.md  # written for the tables' own splits, uncapped (a split= or episodes= run writes <root>/results.md)
readme: README.md  # its study block (between the markers of torchnav/study/readme_block.py) is rewritten as results_doc is; null: left alone
status: false  # true: list each row done / partial / missing with its episode counts; run nothing
report: false  # true: write the tables, figures and findings from what is on disk; run nothing
launcher: joblib  # a hydra/launcher option: joblib, or submitit_local / submitit_slurm (pip install hydra-submitit-launcher)
jobs: 2  # joblib: jobs at once
launcher_overrides: []  # e.g. [hydra.launcher.partition=gpu, hydra.launcher.timeout_min=600]
job: null  # set by the study for each multirun job; not for users

hydra:
  run:
    dir: .
  sweep:
    dir: ${out_root}/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  output_subdir: null
