name: no_untrap
untrap: false
dynamic_goal: true
remapping: true
