# @package _global_
# Proof of learning, run 5 (issue 5): run 4 (proof_of_learning_short_credit.yaml) with the
# training envs free of test-time strategies, as in the study, which applies them at
# evaluation only. Runs 1-4 trained with dynamic goal selection on: the planner held each
# goal until it was reached, so most corner proposals never ran: with uniform corners,
# choosing the least- rather than the most-explored quadrant raised a goal step's explored
# area only from 8.9 to 10.9 m^2; with the strategies off, from 8.0 to 12.9 m^2
# (benchmarks/goal_choice_signal.py, 640 goal steps each).
# Everything else is run 4's, so the two runs differ in this one setting.
defaults:
  - proof_of_learning_short_credit

experiment_name: proof_of_learning_plain_train
train:
  enhance:
    untrap: false
    dynamic_goal: false
    remapping: false
