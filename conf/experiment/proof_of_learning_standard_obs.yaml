# @package _global_
# Proof of learning, run 6 (issue 5): run 5 (proof_of_learning_plain_train.yaml) with the
# standard map observation instead of the compressed RGB map. Runs 3-5 learned fixed
# corner preferences, each giving the least-explored quadrant's corner chance probability
# (0.24-0.25, benchmarks/goal_choice_signal.py), though that choice is what pays (12.9
# against 8.0 m^2 per goal step). In the compressed map, explored free cells and
# unexplored ones differ by 23/255 in each colour channel (PALETTE in
# torchnav/perception/map_rgb.py); the standard map holds exploration as its own 0/1
# channel, locally and over the pooled global map. Everything else is run 5's, so the
# two runs differ in this one setting.
defaults:
  - proof_of_learning_plain_train
  - override /obs: standard

experiment_name: proof_of_learning_standard_obs
