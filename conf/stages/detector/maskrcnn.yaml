# torchvision Mask R-CNN R50-FPN, SemExp's COCO mapping (torchnav/perception/maskrcnn_detector.py)
name: maskrcnn
options:
  checkpoint: ???  # a COCO or fine-tuned state dict: detector.options.checkpoint=PATH
  score_threshold: 0.5
