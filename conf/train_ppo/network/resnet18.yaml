name: resnet18  # torchvision ResNet-18, first conv over the map's channels
pool: 2  # max-pool the map 2x (10 cm cells) before the backbone
weights: null  # a local state dict of pretrained weights (never downloaded)
