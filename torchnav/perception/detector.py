"""The contract every ``Detect`` backend meets, and the ground-truth backend.

A backend is an ``nn.Module`` that names the tensordict entries it reads in
``in_keys`` (a tuple of key names) and maps those tensors, batched (B, ...), to a
(B, H, W) int64 map of :mod:`torchnav.categories` ids, with ``BACKGROUND`` where
nothing is detected. Learned backends read ``rgb``; simulated ones may read the
renderer's ground truth and ``depth``.

>>> import torch
>>> sem = torch.tensor([[[0, 16], [3, 15]]])
>>> torch.equal(GroundTruthDetector()(sem), sem)
True
"""

from __future__ import annotations

import torch
from torch import nn

from torchnav import keys


class Detector(nn.Module):
    """Base class of Detect backends: subclasses set ``in_keys`` and ``forward``."""

    in_keys: tuple[str, ...] = (keys.RGB,)

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError


class GroundTruthDetector(Detector):
    """The renderer's semantic ground truth, copied: the perception upper bound.

    >>> GroundTruthDetector().in_keys
    ('semantic_gt',)
    """

    in_keys = (keys.SEMANTIC_GT,)

    def forward(self, semantic_gt: torch.Tensor) -> torch.Tensor:
        return semantic_gt.clone()
