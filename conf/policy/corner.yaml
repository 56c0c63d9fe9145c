name: corner
