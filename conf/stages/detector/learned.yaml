# segmentation network trained by recipes/train_detector.py (torchnav/perception/learned_detector.py)
name: learned
options:
  checkpoint: outputs/detector_A.pt  # detector_B.pt: the "off-the-shelf" (other domain) one
