# @package _global_
# test-time table row 4: RL (discrete), no dynamic goal selection.
# The study used its detector (RF-DETR for the supplementary rows); gt here, override
# with detector=... . Test-time rows differ only in `enhance`: one trained policy
# evaluates under each with recipes/evaluate.py policy=rl enhance=... .
defaults:
  - override /obs: compressed
  - override /action: discrete
  - override /network: vit
  - override /reward: type2
  - override /enhance: no_dynamic_goal

experiment_name: testtime_discrete_no_dynamic_goal
