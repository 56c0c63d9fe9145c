name: all
untrap: true
dynamic_goal: true
remapping: true
