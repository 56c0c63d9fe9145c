name: height  # map_std with both obstacle channels replaced by max height
