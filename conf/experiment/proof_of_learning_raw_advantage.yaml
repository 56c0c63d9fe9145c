# @package _global_
# Proof of learning, run 9 (issue 5): run 7 (proof_of_learning_type2.yaml) with the raw
# GAE advantages instead of ClipPPOLoss's per-minibatch normalised ones. Runs 7 and 8
# both drifted late to one fixed direction (corner 2; a goal 2.5 m off to one side) as
# their reward and SR fell. Normalising scales a minibatch's advantages to unit spread
# however little of them is signal, so once the critic fits, pure noise still moves the
# policy by full-size steps; in the contextual-bandit check the normalised policy swung
# away from the right answer and the raw one did not (4 of 4 seeds).
defaults:
  - proof_of_learning_type2

experiment_name: proof_of_learning_raw_advantage
train:
  ppo:
    normalize_advantage: false
