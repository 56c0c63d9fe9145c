# @package _global_
# Proof of learning, run 12 (issue 5): run 9 (proof_of_learning_raw_advantage.yaml) with
# the study's frontier action space: one of the 8 largest frontier clusters, scored slot
# by slot from the map's hidden vector and the slot's own features (position, size,
# distance). Runs 3-11 drifted to a fixed corner or direction, a preference that ignores
# the map and loses the spread of the untrained policy; a score shared by all slots
# cannot prefer a slot number, only a kind of frontier. Under uniform choice the largest
# of a goal step's frontiers explores 8.0 m^2 and succeeds 9.1 times per 100 goal steps,
# the smallest 4.6 and 4.5 (benchmarks/frontier_signal.py), but over the whole episode
# (gamma 0.99, lambda 1) the two returns differ by only 0.06 of their spread, so GAE's
# lambda drops to 0.8 (about 5 goal steps) to credit a choice mostly with its own steps.
# 50 iterations (the 2-core machine of this run does about 57 env-steps/s, half of
# run 9's pace), the learning rate decaying to 0 over them.
defaults:
  - proof_of_learning_raw_advantage
  - override /action: frontier

experiment_name: proof_of_learning_frontier
train:
  total_frames: 8000
  eval_every: 25
  ppo:
    lmbda: 0.8
