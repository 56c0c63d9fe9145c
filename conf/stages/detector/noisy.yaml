# ground truth through the seeded error model (rates: torchnav/perception/noisy_detector.py)
name: noisy
options: {}
