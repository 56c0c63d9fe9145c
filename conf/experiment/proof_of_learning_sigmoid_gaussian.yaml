# @package _global_
# Proof of learning, run 8 (issue 5): run 7 (proof_of_learning_type2.yaml) with SemExp's
# continuous goal, sigmoid of a Gaussian with a learned state-independent std, in place
# of the corners. Uniform corners beat random goals on val (0.747 against 0.678) by going
# far, and runs 1-2's Beta (concentrations >= 1, unimodal) cannot put more mass on the
# map's edges than uniform; SemExp's family can, by growing its std. Starting at N(0, 1)
# (goals near the agent), this is learning the untrained network does not have.
defaults:
  - proof_of_learning_type2
  - override /action: continuous

experiment_name: proof_of_learning_sigmoid_gaussian
action:
  goal_distribution: sigmoid_gaussian
