# Table 2 of the seed paper: observation / action / network / reward, one trained policy per
# row (conf/train_ppo/experiment/). As in the paper (its rows 2 and 3 are Table 3's rows 4
# and 3), discrete rows are evaluated without dynamic goal selection and the continuous row
# with every test-time strategy. The reference, compressed / discrete / Transformer / type 2,
# differs from each other row in one choice. train_frames is the PPO budget (high-level
# frames) sized for a CPU; the paper-scale budget is one override away: train_frames=160000.
title: "Table 2: observation, action, network, reward"
paper_table: "2"
reference: compressed_discrete_vit_t2
train_frames: 2000
rows:
  standard_discrete_vit_t2:
    label: "standard / discrete / Transformer / type 2"
    paper: Standard Discrete Transformer Type 2
    train: [experiment=policy_standard_discrete_vit_type2]
    eval: [enhance=no_dynamic_goal]
  compressed_discrete_vit_t2:
    label: "compressed / discrete / Transformer / type 2"
    paper: Compressed Discrete Transformer Type 2
    train: [experiment=policy_compressed_discrete_vit_type2]
    eval: [enhance=no_dynamic_goal]
  compressed_continuous_vit_t2:
    label: "compressed / continuous / Transformer / type 2"
    paper: Compressed Continuous Transformer Type 2
    train: [experiment=policy_compressed_continuous_vit_type2]
    eval: [enhance=all]
  compressed_discrete_cnn_t2:
    label: "compressed / discrete / CNN (ResNet-18) / type 2"
    paper: Compressed Discrete CNN Type 2
    train: [experiment=policy_compressed_discrete_resnet18_type2]
    eval: [enhance=no_dynamic_goal]
  compressed_discrete_vit_t1:
    label: "compressed / discrete / Transformer / type 1"
    paper: Compressed Discrete Transformer Type 1
    train: [experiment=policy_compressed_discrete_vit_type1]
    eval: [enhance=no_dynamic_goal]
