# Table A4 of the seed paper: the PPO clipping parameter (standard / continuous /
# Transformer / type 1).
title: "A4: PPO clipping parameter"
paper_table: A4
reference: clip_0_2
train_frames: 2000
rows:
  clip_0_2:
    label: "clip 0.2"
    paper: "0.2"
    train: [experiment=ppo_clip_0_2]
    eval: [enhance=all]
  clip_0_001:
    label: "clip 0.001"
    paper: "0.001"
    train: [experiment=ppo_clip_0_001]
    eval: [enhance=all]
