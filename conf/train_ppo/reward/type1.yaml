kind: type1  # a1 * explored m^2 gained + a2 * geodesic m of progress to the goal
coefficients: {exploration: 0.02, progress: 0.1}
