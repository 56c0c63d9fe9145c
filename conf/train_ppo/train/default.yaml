# PPO over the macro-step env. Frames are high-level (goal) steps.
split: train
num_scenes: null  # null: every train house; N: only the first N
num_envs: 8
workers: 1  # > 1: a MultiSyncCollector over this many processes (num_envs split among them)
collector: local  # local: this process or `workers` processes; ray: `workers` Ray actors
  # (one CPU each) on this machine or a cluster: pip install torchnav[ray], docs/training.md
ray_address: null  # collector=ray: null starts a local Ray; auto: the cluster `ray start` runs
horizon: 20  # goal steps per env per iteration: 20 x 25 = one 500-step episode
macro_steps: 25
max_steps: 500
enhance:  # test-time strategies in the training envs: off, as in the study (they are applied
  # at evaluation without retraining; the top-level `enhance` group sets the evaluations').
  # With dynamic goal selection on, the planner holds a goal until it is reached, so most
  # of the policy's proposals never run and PPO cannot credit them.
  untrap: false
  dynamic_goal: false
  remapping: false
compile: true  # torch.compile the renderer (2.2x faster collection after ~20 s of compiling per process)
total_frames: 160000
ppo:  # SemExp's settings
  lr: 2.5e-5
  clip: 0.2
  epochs: 4
  minibatch: 32
  value_coef: 0.5
  entropy_coef: 0.001
  max_grad_norm: 0.5
  gamma: 0.99
  lmbda: 0.95
  lr_schedule: constant
  normalize_advantage: true  # per minibatch (ClipPPOLoss); false: the raw GAE advantages
eval_split: val_mini
eval_episodes: 50
eval_num_envs: 8
eval_every: 10  # iterations (and at the end); 0: never
checkpoint_every: 1  # iterations
