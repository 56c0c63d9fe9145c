"""``UnexploredCornerGoal``: the discrete action space's corner whose quadrant is least explored.

The four candidates of :func:`~torchnav.nav.candidate_goal.corner_candidates` lie in
the four quadrants of the local map; every high-level step this policy picks the one
whose quadrant has the smallest explored fraction (``local_map`` channel 1), the lowest
index on a tie. It is the greedy rule that the discrete (corner) PPO policy would have
to learn from the map to explore fastest, so it bounds what learning that one map
feature can add to the corner action space.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from torchnav import keys
from torchnav.map_channels import EXPLORED
from torchnav.nav.candidate_goal import corner_candidates


def quadrant_explored(local_map: torch.Tensor) -> torch.Tensor:
    """Return (B, 4) explored fractions of the quadrants, in corner_candidates() order.

    >>> m = torch.zeros(1, 20, 4, 4, dtype=torch.uint8); m[0, 1, :2, 2:] = 1
    >>> quadrant_explored(m).tolist()  # (row lo, col hi) is corner 1
    [[0.0, 1.0, 0.0, 0.0]]
    """
    e = local_map[:, EXPLORED].float()
    h = e.shape[-1] // 2
    return torch.stack([e[:, :h, :h].mean((1, 2)), e[:, :h, h:].mean((1, 2)),
                        e[:, h:, :h].mean((1, 2)), e[:, h:, h:].mean((1, 2))], 1)


class UnexploredCornerGoal(TensorDictModuleBase):
    """Goal = the corner candidate of the least-explored local-map quadrant.

    It takes no arguments and keeps no per-env state: it reads ``local_map`` (B, C, M, M)
    and writes ``goal`` (B, 2), a (row, col) fraction of the local map, one of the four
    rows of its ``corners`` buffer (:func:`~torchnav.nav.candidate_goal.corner_candidates`).

    Examples:
        >>> import torch
        >>> from tensordict import TensorDict
        >>> m = torch.ones(1, 20, 4, 4, dtype=torch.uint8)
        >>> m[0, 1, 2:, :2] = 0  # (row hi, col lo) unexplored: corner 2
        >>> UnexploredCornerGoal()(TensorDict({"local_map": m}, [1]))["goal"].tolist()
        [[0.949999988079071, 0.05000000074505806]]
    """

    def __init__(self):
        super().__init__()
        self.in_keys, self.out_keys = [keys.LOCAL_MAP], [keys.GOAL]
        self.register_buffer("corners", torch.tensor(corner_candidates()))

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        best = quadrant_explored(td[keys.LOCAL_MAP]).argmin(1)
        return td.set(keys.GOAL, self.corners.to(best.device)[best])
