# @package _global_
# Proof of learning, run 10 (issue 5): run 8 (proof_of_learning_sigmoid_gaussian.yaml,
# SemExp's sigmoid-Gaussian goal) with SemExp's own reward, type 1 (explored area +
# geodesic progress), in place of type 2. Run 8's std, the parameter that leads to far
# goals, barely moved (1.00 -> 1.05), though std 3 explores 8.5 m^2 per goal step
# against std 1's 6.3 (benchmarks/std_signal.py). Type 2's success bonus (2.5 with
# p ~ 0.1 per goal step) is most of a goal step's reward spread; this run tests whether
# the std grows under a reward without it.
defaults:
  - proof_of_learning_sigmoid_gaussian
  - override /reward: type1

experiment_name: proof_of_learning_sigmoid_type1
