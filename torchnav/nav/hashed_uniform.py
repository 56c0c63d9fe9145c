"""Counter-based random numbers: the same draw for an episode whatever env runs it.

>>> import torch
>>> a = hashed_uniform(0, torch.tensor([3, 4]), torch.tensor([0, 0]), 2)
>>> b = hashed_uniform(0, torch.tensor([4]), torch.tensor([0]), 2)
>>> bool((a[1] == b[0]).all()), bool(((a >= 0) & (a < 1)).all())
(True, True)
"""

from __future__ import annotations

import torch

_MASK = 0xFFFFFFFF


def _mix(x: torch.Tensor) -> torch.Tensor:
    for _ in range(3):  # a 32-bit integer hash (stays below 2**59 in int64)
        x = ((x ^ (x >> 16)) * 0x45D9F3B) & _MASK
    return x ^ (x >> 16)


def hashed_uniform(seed: int, episode: torch.Tensor, counter: torch.Tensor, k: int
                   ) -> torch.Tensor:
    """Return (B, k) floats in [0, 1) from (seed, episode index, counter) per env."""
    lane = torch.arange(k, device=episode.device)
    x = _mix((episode.long()[:, None] * 1_000_003 + seed) & _MASK)
    x = _mix((x ^ (counter.long()[:, None] * 7_919 + lane)) & _MASK)
    return (x & 0xFFFFFF).float() / float(1 << 24)
