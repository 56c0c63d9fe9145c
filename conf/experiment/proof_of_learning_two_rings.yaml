# @package _global_
# Proof of learning, run 11 (issue 5): run 9 (proof_of_learning_raw_advantage.yaml) with
# eight fixed candidates, the four local-map corners (about 5.4 m from the agent along
# each axis) and four short hops (about 1 m along each axis), in place of the corners
# alone. Runs 3-9 started at uniform corners, already the best goal rule that ignores
# the map, so they had only map-dependent choices to learn, whose per-goal-step signal
# is near 0. A short hop explores 5.3 m^2 in its goal step against a corner's 8.4
# (uniform over these eight, 480 goal steps, benchmarks/candidate_signal.py), a gap of
# 0.2 of the return's spread that a PPO policy can learn without reading the map: to
# leave the hops and spread over the corners.
defaults:
  - proof_of_learning_raw_advantage

experiment_name: proof_of_learning_two_rings
action:
  candidates: [[0.05, 0.05], [0.05, 0.95], [0.95, 0.05], [0.95, 0.95],
               [0.42, 0.42], [0.42, 0.58], [0.58, 0.42], [0.58, 0.58]]
