# @package _global_
# test-time table row 2: RL (continuous), no remapping mask.
# The study used its detector (RF-DETR for the supplementary rows); gt here, override
# with detector=... . Test-time rows differ only in `enhance`: one trained policy
# evaluates under each with recipes/evaluate.py policy=rl enhance=... .
defaults:
  - override /obs: compressed
  - override /action: continuous
  - override /network: vit
  - override /reward: type2
  - override /enhance: no_remapping

experiment_name: testtime_continuous_no_remapping
