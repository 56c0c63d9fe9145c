name: m240_aug
map_size: 240
augment: true
