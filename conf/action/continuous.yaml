name: continuous  # goal in [0, 1]^2 of the local map
goal_distribution: beta  # beta (per coordinate, unimodal) | sigmoid_gaussian (SemExp's)
