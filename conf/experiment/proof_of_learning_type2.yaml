# @package _global_
# Proof of learning, run 7 (issue 5): run 5 (proof_of_learning_plain_train.yaml) with the
# study's reward type 2 (explored area + 2.5 on success - 0.001 per step) instead of type 1,
# at SemExp's credit horizon (gamma 0.99, lambda 0.95). Under type 1 the one map feature
# that pays per goal step is the least-explored quadrant, and always taking its corner
# (policy=corner_unexplored) lowers SR below uniform corners; type 2 pays for success
# itself. The success bonus comes at the episode's end, up to 20 goal steps after a
# choice, where run 5's gamma 0.9 would weigh it by 0.9^20 = 0.12, so the horizon goes
# back to run 3's with it.
defaults:
  - proof_of_learning_plain_train
  - override /reward: type2

experiment_name: proof_of_learning_type2
train:
  ppo:
    gamma: 0.99
    lmbda: 0.95
