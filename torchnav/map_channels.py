"""The semantic map's channels, named once (SemExp's layout: 4 + 16 channels).

``local_map`` (K, M, M) holds :data:`OBSTACLE`, :data:`EXPLORED`, :data:`CURRENT`
(the agent's cell now), :data:`PAST` (cells visited), then one channel per semantic
id from :data:`FIRST_CATEGORY` on (the 15 categories of ``torchnav.categories`` and
"other"). ``global_map`` holds the first :data:`NUM_POOLED` channels, max-pooled.

>>> from torchnav.categories import CATEGORIES
>>> NUM_MAP_CHANNELS, category_channel(CATEGORIES.index("chair"))
(20, 4)
>>> import torch
>>> maps = torch.arange(2 * 3 * 4).view(2, 3, 2, 2)
>>> env_planes(maps, torch.tensor([0, 1]), torch.tensor([2, 0]))[:, 0, 0].tolist()
[8, 12]
"""

from __future__ import annotations

import torch

from torchnav.categories import NUM_SEMANTIC_CHANNELS

OBSTACLE, EXPLORED, CURRENT, PAST = 0, 1, 2, 3
NUM_POOLED = 4  # the "global 4": obstacle, explored, current, past of the global map
FIRST_CATEGORY = 4  # channel of semantic id 0
NUM_MAP_CHANNELS = FIRST_CATEGORY + NUM_SEMANTIC_CHANNELS


def category_channel(semantic_id):
    """Return the map channel (an int, or a tensor of them) of semantic id(s) ``semantic_id``."""
    return FIRST_CATEGORY + semantic_id


def env_planes(maps: torch.Tensor, envs: torch.Tensor, channels: torch.Tensor) -> torch.Tensor:
    """Return ``maps[envs, channels]``: channel ``channels[i]`` of env ``envs[i]``'s map, for
    ``maps`` (B, K, ...), as one ``index_select`` over the (B K, ...) planes (advanced
    indexing gathers element by element: 13x slower for (16, 20, 240, 240) on the CPU)."""
    k = maps.shape[1]
    return maps.reshape(-1, *maps.shape[2:]).index_select(0, envs * k + channels)
