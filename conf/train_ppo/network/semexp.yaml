name: semexp  # SemExp's global-policy CNN (it max-pools 2x itself)
pool: 1
weights: null
