name: continuous  # goal in [0, 1]^2 of the local map
goal_distribution: beta  # beta (per coordinate, unimodal) | beta_free (starts uniform, may turn U-shaped) | sigmoid_gaussian (SemExp's)
