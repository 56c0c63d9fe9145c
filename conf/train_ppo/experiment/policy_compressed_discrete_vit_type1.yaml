# @package _global_
# policy table row 5.
# The study used its detector (RF-DETR for the supplementary rows); gt here, override
# with detector=... . Test-time rows differ only in `enhance`: one trained policy
# evaluates under each with recipes/evaluate.py policy=rl enhance=... .
defaults:
  - override /obs: compressed
  - override /action: discrete
  - override /network: vit
  - override /reward: type1
  - override /enhance: all

experiment_name: policy_compressed_discrete_vit_type1
