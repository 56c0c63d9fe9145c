# @package _global_
# Proof of learning, run 14 (issue 5): run 10 (proof_of_learning_sigmoid_type1.yaml:
# continuous goal, reward type 1, SemExp's CNN, compressed map, 64 train houses, 2
# workers, no strategies in training) with a Beta goal whose concentrations are exp of a
# zero-initialised layer (action.goal_distribution=beta_free). Untrained, it is exactly
# uniform over the local map, the random-goal policy's distribution, so whatever it
# gains over random goals is learned. It can turn U-shaped (far goals, which explore
# more per goal step: benchmarks/std_signal.py), and on a far-goal bandit it does so
# symmetrically, both concentrations falling below 1, where the sigmoid-Gaussian of runs
# 8 and 10 only shifted its mean to one side (tests/test_policy.py). The step is the
# frontier bandit's 2.5e-3 constant (run 13), and GAE's lambda 0.8 as in runs 12-13:
# type 1's gradient on the goal's spread has SNR +0.083 at gamma 0 against +0.047 at
# 0.99 (std_signal.txt).
defaults:
  - proof_of_learning_sigmoid_type1

experiment_name: proof_of_learning_beta_free
action:
  goal_distribution: beta_free
train:
  total_frames: 8000  # 50 iterations, 55 min on the 2-core machine of the run
  eval_every: 25
  ppo:
    lr: 2.5e-3
    lr_schedule: constant
    lmbda: 0.8
    normalize_advantage: false  # raw, as in runs 9 and 12-13 and the frontier bandit
