# @package _global_
# Proof of learning, run 3 (issue 5): the two runs of proof_of_learning.yaml (continuous
# Beta goals at lr 2.5e-4) left the policy near its uniform start. Here the action is
# the study's discrete one (the 4 local-map corners: a Categorical moves further per
# update than a Beta), at a higher learning rate that decays linearly to 0; SemExp's
# CNN, compressed map and reward type 1 as before, on 64 train houses, about an hour.
defaults:
  - override /obs: compressed
  - override /action: discrete
  - override /network: semexp
  - override /reward: type1

experiment_name: proof_of_learning_corners
train:
  enhance: ${enhance}  # train with the evaluations' strategies, as these runs were made
  num_scenes: 64
  total_frames: 16000
  workers: 2
  eval_every: 25
  eval_episodes: 20
  ppo:
    lr: 7.0e-4
    lr_schedule: linear
