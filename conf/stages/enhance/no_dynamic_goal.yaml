name: no_dynamic_goal
untrap: true
dynamic_goal: false
remapping: true
