name: none
untrap: false
dynamic_goal: false
remapping: false
