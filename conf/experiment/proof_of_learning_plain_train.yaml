# @package _global_
# Proof of learning, run 5 (issue 5): run 4 (proof_of_learning_short_credit.yaml) with the
# training envs free of test-time strategies, as in the study, which applies them at
# evaluation only. Runs 1-4 trained with dynamic goal selection on: the planner held each
# goal until it was reached, so most corner proposals never ran, and with uniform corners
# the quadrant a proposal pointed at did not change the area its goal step explored
# (regression slope +0.6 m^2 per unit explored fraction, 640 goal steps); with it off,
# choosing the least-explored quadrant explored 11.6 m^2 against 6.2 for the most-explored.
# Everything else is run 4's, so the two runs differ in this one setting.
defaults:
  - proof_of_learning_short_credit

experiment_name: proof_of_learning_plain_train
train:
  enhance:
    untrap: false
    dynamic_goal: false
    remapping: false
