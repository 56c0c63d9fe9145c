# @package _global_
# Proof of learning on this CPU (issue 5): about an hour of PPO on 64 train houses with
# SemExp's small CNN, compressed map, continuous goals and reward type 1. The learning
# rate is 10x SemExp's (2.5e-5 is tuned for 10M-frame runs); everything else is default.
# (A first run on 16 houses, 8000 frames, learned its houses but not val_mini: see
# benchmarks/results/ppo_proof_of_learning.txt.)
defaults:
  - override /obs: compressed
  - override /action: continuous
  - override /network: semexp
  - override /reward: type1

experiment_name: proof_of_learning
train:
  enhance: ${enhance}  # train with the evaluations' strategies, as these runs were made
  num_scenes: 64
  total_frames: 16000
  workers: 2
  eval_every: 30
  eval_episodes: 20
  ppo:
    lr: 2.5e-4
