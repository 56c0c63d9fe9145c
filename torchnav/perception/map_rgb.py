"""The compressed map: one RGB colour per cell, and its exact inverse.

Each cell of a ``local_map`` (K = 4 + 16 channels) gets one *code*, the first that
applies in this priority order:

1. a category (0..14, then 15 "other"; the lowest id wins where several overlap, so the
   six goal categories win over the rest);
2. the agent's current cell;
3. the past path;
4. obstacle;
5. free (explored, no obstacle);
6. unexplored.

Categories come first so that the category of every mapped cell survives the round
trip (the agent never stands on an object, so its mark is lost only to mapping noise).
Codes map to :data:`PALETTE` colours (category colours from ``torchnav.colors``),
all distinct, so :func:`decode_map_rgb` recovers the code of every cell exactly.

>>> import torch
>>> local = torch.zeros(1, 20, 2, 2, dtype=torch.uint8)
>>> local[0, 1] = 1; local[0, 0, 0, 0] = 1; local[0, 4 + 3, 1, 1] = 1  # a bed cell
>>> decode_map_rgb(encode_map_rgb(local))[0].tolist()
[[2, 1], [1, 8]]
"""

from __future__ import annotations

import torch

from torchnav import map_channels as channel
from torchnav.categories import NUM_SEMANTIC_CHANNELS
from torchnav.colors import semantic_colors

UNEXPLORED, FREE, OBSTACLE, PAST, AGENT = 0, 1, 2, 3, 4
FIRST_CATEGORY = 5  # code of category c is FIRST_CATEGORY + c
NUM_CODES = FIRST_CATEGORY + NUM_SEMANTIC_CHANNELS
PALETTE = torch.cat([
    torch.tensor([(255, 255, 255), (232, 232, 232), (96, 96, 96), (255, 170, 120),
                  (255, 0, 0)], dtype=torch.uint8),
    torch.from_numpy(semantic_colors()[:NUM_SEMANTIC_CHANNELS]),
])
assert torch.unique(PALETTE, dim=0).shape[0] == NUM_CODES, "map colours must be distinct"


# Each code's layer, from the lowest priority up (the module doc's order reversed): a
# cell takes the code of its highest-ranked marked channel, rank 0 being unexplored.
LAYERS = [(channel.EXPLORED, FREE), (channel.OBSTACLE, OBSTACLE), (channel.PAST, PAST),
          (channel.CURRENT, AGENT)]
LAYERS += [(channel.FIRST_CATEGORY + c, FIRST_CATEGORY + c)
           for c in reversed(range(NUM_SEMANTIC_CHANNELS))]
RANK = torch.zeros(channel.FIRST_CATEGORY + NUM_SEMANTIC_CHANNELS, dtype=torch.uint8)
for _rank, (_ch, _) in enumerate(LAYERS, 1):
    RANK[_ch] = _rank
CODE_OF_RANK = torch.tensor([UNEXPLORED] + [code for _, code in LAYERS])
RGB_OF_RANK = PALETTE[CODE_OF_RANK].T.contiguous()  # (3, ranks)


def map_ranks(local: torch.Tensor) -> torch.Tensor:
    """Return the (B, M * M) int64 rank of each cell of a (B, K, M, M) 0/1 map: the
    highest :data:`RANK` among its marked channels, by one product and a max over the
    channels (20 masked fills, one per layer, cost 9x more on a CPU).

    >>> local = torch.zeros(1, 20, 1, 2, dtype=torch.uint8)
    >>> local[0, 1] = 1; local[0, 4 + 3, 0, 1] = 1  # explored; a bed cell
    >>> CODE_OF_RANK[map_ranks(local)].tolist()
    [[1, 8]]
    """
    if local.dtype not in (torch.uint8, torch.bool):
        raise ValueError(f"local_map must be a uint8 or bool 0/1 map; got {local.dtype}")
    local = local.view(torch.uint8)
    if local.numel() and int(local.amax()) > 1:
        raise ValueError(f"local_map must be a 0/1 map; got values up to {int(local.amax())}")
    rank = RANK.to(local.device)[:, None, None]
    return (local * rank).amax(1).flatten(1).long()


def map_codes(local: torch.Tensor) -> torch.Tensor:
    """Return (B, M, M) int64 codes of a (B, K, M, M) 0/1 map (priority in the module doc)."""
    return CODE_OF_RANK.to(local.device).index_select(
        0, map_ranks(local).view(-1)).view(local.shape[0], *local.shape[2:])


def encode_map_rgb(local: torch.Tensor) -> torch.Tensor:
    """Return the (B, 3, M, M) uint8 RGB image of a (B, K, M, M) 0/1 map."""
    rank = map_ranks(local).view(-1)
    rgb = RGB_OF_RANK.to(local.device)
    shape = (local.shape[0], *local.shape[2:])
    return torch.stack([rgb[c].index_select(0, rank).view(shape) for c in range(3)], 1)


def decode_map_rgb(rgb: torch.Tensor) -> torch.Tensor:
    """Return the (B, M, M) codes of an image made by :func:`encode_map_rgb`; -1 for a
    colour outside the palette."""
    pal = PALETTE.to(rgb.device)
    match = (rgb[:, None] == pal[None, :, :, None, None]).all(2)  # (B, codes, M, M)
    return torch.where(match.any(1), match.byte().argmax(1), -1)
