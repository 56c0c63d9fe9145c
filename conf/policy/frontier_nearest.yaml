name: frontier_nearest
