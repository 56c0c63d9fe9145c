# @package _global_
# test-time table row 3: RL (continuous), all enhancements.
# The study used its detector (RF-DETR for the supplementary rows); gt here, override
# with detector=... . Test-time rows differ only in `enhance`: one trained policy
# evaluates under each with recipes/evaluate.py policy=rl enhance=... .
defaults:
  - override /obs: compressed
  - override /action: continuous
  - override /network: vit
  - override /reward: type2
  - override /enhance: all

experiment_name: testtime_continuous_all
