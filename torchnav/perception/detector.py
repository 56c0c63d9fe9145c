"""The contract every ``Detect`` backend meets, and the ground-truth backend.

A backend is an ``nn.Module`` that names the tensordict entries it reads in
``in_keys`` (a tuple of key names) and maps those tensors, batched (B, ...), to a
(B, H, W) int64 map of :mod:`torchnav.categories` ids, with ``BACKGROUND`` where
nothing is detected. Learned backends read ``rgb``; simulated ones may read the
renderer's ground truth and ``depth``.
"""

from __future__ import annotations

import torch
from torch import nn

from torchnav import keys


class Detector(nn.Module):
    """Base class of Detect backends: subclasses set ``in_keys`` and ``forward``.

    Attributes:
        in_keys: names of the tensordict entries ``forward`` reads, in argument order.

    Examples:
        >>> from torchnav.categories import BACKGROUND
        >>> class NothingDetector(Detector):
        ...     def forward(self, rgb):
        ...         return torch.full(rgb.shape[:3], BACKGROUND)
        >>> NothingDetector()(torch.zeros(2, 4, 6, 3, dtype=torch.uint8)).shape
        torch.Size([2, 4, 6])
    """

    in_keys: tuple[str, ...] = (keys.RGB,)

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError


class GroundTruthDetector(Detector):
    """The renderer's semantic ground truth, copied: the perception upper bound.

    Examples:
        >>> GroundTruthDetector().in_keys
        ('semantic_gt',)
        >>> sem = torch.tensor([[[0, 16], [3, 15]]])
        >>> torch.equal(GroundTruthDetector()(sem), sem)
        True
    """

    in_keys = (keys.SEMANTIC_GT,)

    def forward(self, semantic_gt: torch.Tensor) -> torch.Tensor:
        return semantic_gt.clone()
