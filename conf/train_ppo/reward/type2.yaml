kind: type2  # a1 * explored m^2 gained + a3 on success - a4 per low-level step
coefficients: {exploration: 0.02, success: 2.5, step_penalty: 0.001}
