name: frontier  # one of the num_frontiers largest frontier clusters (empty slots masked)
num_frontiers: 8
