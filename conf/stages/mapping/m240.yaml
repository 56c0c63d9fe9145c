name: m240
map_size: 240
augment: false
