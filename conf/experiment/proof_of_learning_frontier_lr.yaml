# @package _global_
# Proof of learning, run 13 (issue 5): run 12 (proof_of_learning_frontier.yaml) at a
# constant learning rate of 2.5e-3 instead of 7e-4 decaying linearly to 0. Run 12's
# frontier head did not move at all (p(largest frontier) 0.356 after, 0.357 before) with
# clip fraction 0 in every iteration. In a synthetic bandit at about run 12's signal to
# noise (reward 0.1 more for the largest frontier, noise sd 0.8, 160 samples per update;
# benchmarks/frontier_bandit.py), run 12's schedule leaves the right slot's probability
# at 0.25 after 50 updates, while 2.5e-3 constant raises it to 0.45: the step, not the
# signal, was what kept run 12 still.
defaults:
  - proof_of_learning_frontier

experiment_name: proof_of_learning_frontier_lr
train:
  ppo:
    lr: 2.5e-3
    lr_schedule: constant
