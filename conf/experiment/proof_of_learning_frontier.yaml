# @package _global_
# Proof of learning, run 12 (issue 5): run 9 (proof_of_learning_raw_advantage.yaml) with
# the study's frontier action space: one of the 8 largest frontier clusters, scored slot
# by slot from the map's hidden vector and the slot's own features (position, size,
# distance). Runs 3-11 drifted to a fixed corner or direction, a preference that ignores
# the map and loses the spread of the untrained policy. A slot score shared by all slots
# cannot prefer a slot number, only a kind of frontier (near, far, large), which is a
# map-dependent choice by construction.
defaults:
  - proof_of_learning_raw_advantage
  - override /action: frontier

experiment_name: proof_of_learning_frontier
