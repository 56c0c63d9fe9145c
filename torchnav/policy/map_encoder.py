"""``MapEncoder``: the actor-critic trunk: map backbone + orientation and goal embeddings.

The map (``map_std`` float, ``map_rgb`` uint8 scaled to [0, 1]) is max-pooled by
``pool`` (SemExp feeds its CNN a 2x max-pooled map too; :func:`max_pooled`, before the
scaling), run through the backbone, and its features are joined with 8-wide embeddings
of the orientation bin (72) and of the goal category (6), as in SemExp, then two
``hidden``-wide ReLU layers (256 by default).

The convolutional backbones (ResNet-18, SemExp's CNN) take the pooled map in
channels-last layout (their weights stay contiguous), in which oneDNN's CPU convolutions
run faster,
forward and backward (``benchmarks/policy_trunk.py``); the values are the same up to
the summation order.
"""

from __future__ import annotations

import functools

import torch
from torch import nn

from torchnav.categories import GOAL_CATEGORIES
from torchnav.perception.map_observation import NUM_ORIENTATIONS
from torchnav.policy.backbones import backbone, load_backbone_weights

CONVOLUTIONAL = ("resnet18", "semexp")  # the backbones run in channels-last layout


def max_pooled(maps: torch.Tensor, pool: int) -> torch.Tensor:
    """Return ``max_pool2d(maps, pool)`` of (N, C, H, W) maps whose sides ``pool`` divides,
    in their dtype, as a running ``maximum`` over row slices, then over column slices:
    the same values as ``max_pool2d`` (a maximum is exact, and commutes with the uint8
    maps' scaling to [0, 1]), 15x faster on the CPU for (32, 24, 240, 240) uint8 maps.

    >>> maps = torch.arange(16, dtype=torch.uint8).view(1, 1, 4, 4)
    >>> max_pooled(maps, 2).tolist()
    [[[[5, 7], [13, 15]]]]
    """
    if pool == 1:
        return maps
    rows = functools.reduce(torch.maximum, (maps[..., i::pool, :] for i in range(pool)))
    return functools.reduce(torch.maximum, (rows[..., i::pool] for i in range(pool)))


class MapEncoder(nn.Module):
    """Map + orientation + goal category -> ``hidden`` features; see the module doc.

    Args:
        network: the backbone, one of ``backbones.NETWORKS``.
        in_channels: channels of the map observation.
        map_size: side of the map observation, cells.
        pool: max-pool factor before the backbone (>= 1, divides ``map_size``).
        hidden: width of the two ReLU layers and of the output.
        weights: a local file of pretrained backbone weights, or None.
        **backbone_options: ViT options of :func:`~torchnav.policy.backbones.backbone`
            (``patches_per_side``, ``vit_layers``, ...).

    Examples:
        >>> enc = MapEncoder("semexp", in_channels=3, map_size=240)
        >>> enc(torch.zeros(2, 3, 240, 240, dtype=torch.uint8), torch.tensor([0, 71]),
        ...     torch.tensor([0, 5])).shape
        torch.Size([2, 256])
    """

    def __init__(self, network: str, in_channels: int, map_size: int, pool: int = 1,
                 hidden: int = 256, weights: str | None = None, **backbone_options):
        super().__init__()
        if pool < 1 or map_size % pool:
            raise ValueError(f"pool={pool} must be >= 1 and divide map_size={map_size}")
        self.in_channels, self.map_size, self.pool = in_channels, map_size, pool
        self.backbone, width = backbone(network, in_channels, map_size // pool,
                                        **backbone_options)
        if weights:
            load_backbone_weights(self.backbone, weights)
        # the input alone goes channels-last: contiguous weights keep torch.distributed's
        # weight sync (the Ray collector's) working; convolutions follow their input
        self.memory_format = torch.channels_last if network in CONVOLUTIONAL \
            else torch.contiguous_format
        self.orientation = nn.Embedding(NUM_ORIENTATIONS, 8)
        self.goal = nn.Embedding(len(GOAL_CATEGORIES), 8)
        self.mlp = nn.Sequential(nn.Linear(width + 16, hidden), nn.ReLU(),
                                 nn.Linear(hidden, hidden), nn.ReLU())
        self.width = hidden

    def forward(self, obs: torch.Tensor, orientation: torch.Tensor,
                goal_category: torch.Tensor) -> torch.Tensor:
        if obs.shape[-3:] != (self.in_channels, self.map_size, self.map_size):
            raise ValueError(f"map observation of shape {tuple(obs.shape[-3:])}: this "
                             f"network takes ({self.in_channels}, {self.map_size}, "
                             f"{self.map_size}); check obs and mapping.map_size")
        lead = obs.shape[:-3]
        x = max_pooled(obs.reshape(-1, *obs.shape[-3:]), self.pool)
        x = x.contiguous(memory_format=self.memory_format)  # .float() keeps the layout
        x = x.float() / 255.0 if x.dtype == torch.uint8 else x.float()
        feats = torch.cat([self.backbone(x), self.orientation(orientation.reshape(-1)),
                           self.goal(goal_category.reshape(-1))], -1)
        return self.mlp(feats).reshape(*lead, -1)
