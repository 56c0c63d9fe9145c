name: discrete  # one of fixed (row, col) candidates of the local map: its corners
candidates: [[0.05, 0.05], [0.05, 0.95], [0.95, 0.05], [0.95, 0.95]]
