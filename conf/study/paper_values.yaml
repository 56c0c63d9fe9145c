# The seed paper's tables, transcribed as printed (/work/shared/seed/000_6fcfdaf0588b76a9.txt):
# SR, SPL, D-SR, D-SPL in %, DTS, D-DTS in metres, on Gibson val (the paper's benchmark, not
# ours). table -> row -> metrics; a study row names its paper row with `paper:`.
"1":  # Table 1: perception (Corner C, Frontier F; size; aug. yes/no)
  C MRCNN 480 aug: {SR: 77.7, SPL: 40.9, DTS: 1.047, D-SR: 61.6, D-SPL: 38.6, D-DTS: 1.641}
  C RedNet 480 aug: {SR: 80.9, SPL: 43.9, DTS: 0.851, D-SR: 65.5, D-SPL: 41.6, D-DTS: 1.488}
  C RF-DETR-Seg 480 aug: {SR: 77.6, SPL: 44.2, DTS: 0.991, D-SR: 64.1, D-SPL: 42.4, D-DTS: 1.512}
  C RF-DETR+SAM2 480 aug: {SR: 77.1, SPL: 44.7, DTS: 1.112, D-SR: 63.8, D-SPL: 42.6, D-DTS: 1.669}
  C YOLO11-XL 480 aug: {SR: 76.0, SPL: 42.6, DTS: 1.147, D-SR: 62.8, D-SPL: 40.8, D-DTS: 1.668}
  C FT-MRCNN 480 aug: {SR: 83.8, SPL: 47.6, DTS: 0.800, D-SR: 69.5, D-SPL: 45.3, D-DTS: 1.425}
  C FT-MRCNN 240 aug: {SR: 78.7, SPL: 45.2, DTS: 1.135, D-SR: 64.8, D-SPL: 43.1, D-DTS: 1.658}
  C FT-MRCNN 480 no aug: {SR: 83.3, SPL: 44.2, DTS: 0.771, D-SR: 63.5, D-SPL: 41.2, D-DTS: 1.727}
  F MRCNN 480 aug: {SR: 71.2, SPL: 38.5, DTS: 1.428, D-SR: 49.1, D-SPL: 33.5, D-DTS: 2.086}
  F RedNet 480 aug: {SR: 75.0, SPL: 40.9, DTS: 1.114, D-SR: 53.1, D-SPL: 35.7, D-DTS: 1.876}
  F FT-MRCNN 480 aug: {SR: 79.9, SPL: 45.8, DTS: 0.892, D-SR: 57.2, D-SPL: 39.7, D-DTS: 1.714}
  F RF-DETR-Seg 480 aug: {SR: 72.9, SPL: 40.3, DTS: 1.183, D-SR: 53.6, D-SPL: 36.6, D-DTS: 1.871}
  F RF-DETR+SAM2 480 aug: {SR: 72.8, SPL: 43.7, DTS: 1.416, D-SR: 53.6, D-SPL: 39.2, D-DTS: 2.006}
  F YOLO11-XL 480 aug: {SR: 69.5, SPL: 39.0, DTS: 1.514, D-SR: 49.8, D-SPL: 34.6, D-DTS: 2.106}
  F FT-MRCNN 240 aug: {SR: 79.6, SPL: 43.6, DTS: 1.033, D-SR: 61.0, D-SPL: 40.1, D-DTS: 1.742}
  F FT-MRCNN 480 no aug: {SR: 78.0, SPL: 42.5, DTS: 1.000, D-SR: 53.4, D-SPL: 36.3, D-DTS: 1.791}
"2":  # Table 2: observation / action / network / reward
  Standard Discrete Transformer Type 2: {SR: 83.4, SPL: 43.8, DTS: 0.717, D-SR: 66.3, D-SPL: 41.0, D-DTS: 1.501}
  Compressed Discrete Transformer Type 2: {SR: 83.8, SPL: 43.3, DTS: 0.685, D-SR: 65.8, D-SPL: 40.3, D-DTS: 1.572}
  Compressed Continuous Transformer Type 2: {SR: 84.4, SPL: 48.2, DTS: 0.741, D-SR: 69.6, D-SPL: 45.8, D-DTS: 1.415}
  Compressed Discrete CNN Type 2: {SR: 83.7, SPL: 43.3, DTS: 0.706, D-SR: 65.8, D-SPL: 40.5, D-DTS: 1.548}
  Compressed Discrete Transformer Type 1: {SR: 85.2, SPL: 45.8, DTS: 0.664, D-SR: 67.8, D-SPL: 43.0, D-DTS: 1.346}
"3":  # Table 3: test-time strategies (untrap, dynamic goal, remapping)
  Continuous no untrap: {SR: 81.3, SPL: 47.3, DTS: 0.741, D-SR: 69.1, D-SPL: 45.3, D-DTS: 1.509}
  Continuous no remapping: {SR: 82.6, SPL: 48.0, DTS: 0.817, D-SR: 70.1, D-SPL: 45.9, D-DTS: 1.384}
  Continuous all: {SR: 84.4, SPL: 48.2, DTS: 0.741, D-SR: 69.6, D-SPL: 45.8, D-DTS: 1.415}
  Discrete no dynamic goal: {SR: 83.8, SPL: 43.3, DTS: 0.685, D-SR: 65.8, D-SPL: 40.3, D-DTS: 1.572}
  Discrete all: {SR: 85.3, SPL: 47.5, DTS: 0.632, D-SR: 69.8, D-SPL: 44.9, D-DTS: 1.397}
A3:  # frontier goal selection (no DTS columns printed)
  Default: {SR: 72.9, SPL: 40.3, D-SR: 53.6, D-SPL: 36.6}
  Nearest: {SR: 66.8, SPL: 33.3, D-SR: 44.7, D-SPL: 30.5}
  Farthest: {SR: 58.7, SPL: 36.9, D-SR: 43.9, D-SPL: 30.3}
A4:  # PPO clipping parameter
  "0.2": {SR: 78.3, SPL: 44.3, D-SR: 63.4, D-SPL: 42.4}
  "0.001": {SR: 76.6, SPL: 43.6, D-SR: 62.1, D-SPL: 41.7}
A5:  # height map
  With Obstacle Map: {SR: 78.3, SPL: 44.3, D-SR: 63.4, D-SPL: 42.4}
  With Height Map: {SR: 75.1, SPL: 43.3, D-SR: 63.1, D-SPL: 41.9}
