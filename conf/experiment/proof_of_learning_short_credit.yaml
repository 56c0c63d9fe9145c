# @package _global_
# Proof of learning, run 4 (issue 5): run 3 (proof_of_learning_corners.yaml) with a short
# credit horizon. At gamma 0.99 and lambda 0.95 a goal step's advantage sums TD errors
# over about 17 goal steps (the whole episode), so the return of a corner choice is
# dominated by the house and the later choices; gamma 0.9 and lambda 0.8 (about 3.5 goal
# steps) credit the choice mostly with the area and progress of the next few goal steps.
# Everything else is run 3's, so the two runs differ in this one setting.
defaults:
  - proof_of_learning_corners

experiment_name: proof_of_learning_short_credit
train:
  ppo:
    gamma: 0.9
    lmbda: 0.8
