"""``SemExpCNN``: the global-policy map encoder of SemExp (Chaplot et al., 2020), as a reference.

Max-pool 2x, then five 3x3 convolutions (32, 64, 128, 64, 32 channels) with ReLU and
a 2x max-pool after each of the first three, flattened: ``32 * (S / 16) ^ 2``
features for an S x S map (S / 16 rounded down, as SemExp's pools do).
"""

from __future__ import annotations

import torch
from torch import nn


class SemExpCNN(nn.Module):
    """SemExp's map CNN; see the module doc.

    Args:
        in_channels: channels of the input map.
        image_size: side S of the square input map (>= 16).

    Examples:
        >>> net = SemExpCNN(in_channels=24, image_size=240)
        >>> net(torch.zeros(1, 24, 240, 240)).shape, net.width
        (torch.Size([1, 7200]), 7200)
    """

    def __init__(self, in_channels: int, image_size: int):
        super().__init__()
        if image_size < 16:
            raise ValueError(f"image_size={image_size}: SemExp's CNN halves the map four "
                             "times, so its side must be >= 16")
        chans = (in_channels, 32, 64, 128, 64, 32)
        layers: list[nn.Module] = [nn.MaxPool2d(2)]
        for i in range(5):
            layers += [nn.Conv2d(chans[i], chans[i + 1], 3, padding=1), nn.ReLU()]
            if i < 3:
                layers.append(nn.MaxPool2d(2))
        self.net = nn.Sequential(*layers, nn.Flatten())
        self.width = 32 * (image_size // 16) ** 2

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)
