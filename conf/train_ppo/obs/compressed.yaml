name: compressed  # map_rgb: the map as one RGB image
