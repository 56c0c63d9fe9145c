# Table 3 of the seed paper: test-time strategies. One trained policy per action space
# (shared with the policy table's rows), evaluated under each set of strategies.
title: "Table 3: test-time strategies"
paper_table: "3"
reference: continuous_all
train_frames: 2000
rows:
  continuous_no_untrap:
    label: "RL (continuous), no untrap helper"
    paper: Continuous no untrap
    train: [experiment=policy_compressed_continuous_vit_type2]
    eval: [enhance=no_untrap]
  continuous_no_remapping:
    label: "RL (continuous), no remapping mask"
    paper: Continuous no remapping
    train: [experiment=policy_compressed_continuous_vit_type2]
    eval: [enhance=no_remapping]
  continuous_all:
    label: "RL (continuous), all strategies"
    paper: Continuous all
    train: [experiment=policy_compressed_continuous_vit_type2]
    eval: [enhance=all]
  discrete_no_dynamic_goal:
    label: "RL (discrete), no dynamic goal selection"
    paper: Discrete no dynamic goal
    train: [experiment=policy_compressed_discrete_vit_type2]
    eval: [enhance=no_dynamic_goal]
    vs: discrete_all
  discrete_all:
    label: "RL (discrete), all strategies"
    paper: Discrete all
    train: [experiment=policy_compressed_discrete_vit_type2]
    eval: [enhance=all]
