name: continuous  # goal in [0, 1]^2 of the local map, Beta per coordinate
