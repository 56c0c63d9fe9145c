name: rl  # a policy trained by recipes/train_ppo.py
checkpoint: null  # its policy.pt (or checkpoint.pt); the network settings come from the file
sample: true  # sample the goal (as SemExp evaluates); false: the mean / most likely goal
