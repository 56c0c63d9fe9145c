name: frontier_farthest
