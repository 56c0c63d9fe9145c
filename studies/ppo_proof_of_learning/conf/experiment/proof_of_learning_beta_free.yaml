# @package _global_
# Proof of learning, run 14 (issue 5; studies/ppo_proof_of_learning/README.md), the run
# that learned. Train it with
#   python recipes/train_ppo.py --config-dir studies/ppo_proof_of_learning/conf \
#       experiment=proof_of_learning_beta_free
# SemExp's CNN on the compressed map, reward type 1, 64 train houses, 8 envs over 2
# workers, no test-time strategies in the training envs, and a continuous goal drawn from
# a Beta per coordinate whose concentrations are exp of a zero-initialised layer
# (beta_free): untrained it is exactly uniform over the local map, the random-goal
# policy's distribution, so whatever it gains over random goals is learned, and it can
# turn U-shaped (far goals, which explore more per goal step: probes/std_signal.py).
# PPO at the frontier bandit's step (2.5e-3 constant, run 13: probes/frontier_bandit.py),
# GAE lambda 0.8 (runs 12-13) and raw advantages (runs 9, 12-13); 8000 goal steps = 50
# iterations, 55 min on the 2-core machine of the run.
# This file is runs 3, 4, 5, 7, 8, 10 and 14's chain of configs (each inheriting the one
# before) flattened into one: it composes to the same train_ppo config.
defaults:
  - override /obs: compressed
  - override /action: continuous
  - override /network: semexp
  - override /reward: type1

experiment_name: proof_of_learning_beta_free
action:
  goal_distribution: beta_free
train:
  num_scenes: 64
  workers: 2
  enhance:
    # The chain left a copy of the evaluations' enhance name here; kept so that the
    # run's config.json (which resume=true checks) is the same as the original run's.
    name: ${enhance.name}
    untrap: false
    dynamic_goal: false
    remapping: false
  total_frames: 8000
  eval_every: 25
  eval_episodes: 20
  ppo:
    lr: 2.5e-3
    lr_schedule: constant
    gamma: 0.99
    lmbda: 0.8
    normalize_advantage: false
