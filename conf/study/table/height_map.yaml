# Table A5 of the seed paper: obstacle map vs height map. The obstacle-map row is the PPO
# table's clip 0.2 policy (the paper prints the same figures for both), so it shares its
# training.
title: "A5: height map"
paper_table: A5
reference: obstacle_map
train_frames: 2000
rows:
  obstacle_map:
    label: "with obstacle map"
    paper: With Obstacle Map
    train: [experiment=ppo_clip_0_2]
    eval: [enhance=all]
  height_map:
    label: "with height map"
    paper: With Height Map
    train: [experiment=height_map]
    eval: [enhance=all]
