name: frontier
