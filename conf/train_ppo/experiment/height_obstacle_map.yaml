# @package _global_
# height-map ablation: binary obstacle map (standard observation).
# The study used its detector (RF-DETR for the supplementary rows); gt here, override
# with detector=... . Test-time rows differ only in `enhance`: one trained policy
# evaluates under each with recipes/evaluate.py policy=rl enhance=... .
defaults:
  - override /obs: standard
  - override /action: continuous
  - override /network: vit
  - override /reward: type1
  - override /enhance: all

experiment_name: height_obstacle_map
