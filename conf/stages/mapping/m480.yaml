name: m480
map_size: 480
augment: false
