# @package _global_
# Proof of learning on this CPU (issue 5): about an hour of PPO on 16 train houses with
# SemExp's small CNN, compressed map, continuous goals and reward type 1. The learning
# rate is 10x SemExp's (2.5e-5 is tuned for 10M-frame runs); everything else is default.
defaults:
  - override /obs: compressed
  - override /action: continuous
  - override /network: semexp
  - override /reward: type1

experiment_name: proof_of_learning
train:
  num_scenes: 16
  total_frames: 8000
  eval_every: 10
  eval_episodes: 20
  ppo:
    lr: 2.5e-4
