name: no_remapping
untrap: true
dynamic_goal: true
remapping: false
