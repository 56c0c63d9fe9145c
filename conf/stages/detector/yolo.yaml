# ultralytics YOLO11-seg (torchnav/perception/yolo_detector.py): recipes/train_yolo.py trains one in-domain
name: yolo
options:
  checkpoint: ???  # a YOLO segmentation .pt: detector.options.checkpoint=PATH
  score_threshold: 0.25
