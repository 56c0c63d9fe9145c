name: corner_unexplored  # the corner of the least-explored local-map quadrant, every goal step
