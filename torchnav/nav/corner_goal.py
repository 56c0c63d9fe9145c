"""``CornerGoal``: Stubborn-style rotation through the map corners (with MOPA's randomness).

At an episode's start the policy fixes the four corners of the local window around the
start (``margin`` cells inside its edge), each jittered by up to ``jitter`` of the
window, picks a random first corner and a random turning sense. It then keeps a corner
until the agent is within ``reach`` metres of it or ``patience`` high-level steps have
passed, and moves on to the next. The goal is the corner's position in the current
local map (clamped into it), as a (row, col) fraction.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from torchnav import keys
from torchnav.nav.hashed_uniform import hashed_uniform

_CORNERS = ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0))  # counter-clockwise (x, y)


class CornerGoal(TensorDictModuleBase):
    """Corner-rotation goal policy; see the module doc.

    Args:
        map_size: side of the local map, cells.
        resolution: metres per local-map cell.
        margin: cells between the window's edge and its (unjittered) corners.
        jitter: each corner is pulled toward the start by up to this fraction of its
            offset (per coordinate, seeded per episode).
        reach: metres from the corner at which the agent moves on to the next.
        patience: high-level steps after which the next corner is taken anyway.
        seed: seed of the corners' jitter, first corner and turning sense.

    Per-env state (buffers, sized on the first call): ``corners`` (B, 4, 2) world x, y of
    the episode's corners, ``current`` (B,) the corner it heads for, ``sense`` (B,) its
    turning sense (1 or 3 corners per step), ``held_steps`` (B,) goal steps on it so far.

    Examples:
        >>> from tensordict import TensorDict
        >>> pol = CornerGoal(map_size=240, seed=0)
        >>> td = TensorDict({"pose": torch.tensor([[6.0, 6.0, 0.0]]),
        ...                  "local_map_origin": torch.zeros(1, 2),
        ...                  "episode_index": torch.tensor([0]),
        ...                  "episode_steps": torch.tensor([0])}, [1])
        >>> g = pol(td)["goal"][0]
        >>> bool(((g < 0.3) | (g > 0.7)).all())  # near a corner of the window
        True
    """

    def __init__(self, map_size: int = 240, resolution: float = 0.05, margin: int = 10,
                 jitter: float = 0.1, reach: float = 1.0, patience: int = 8, seed: int = 0):
        super().__init__()
        self.in_keys = [keys.POSE, keys.MAP_ORIGIN, keys.EPISODE_INDEX, keys.EPISODE_STEPS]
        self.out_keys = [keys.GOAL]
        self.m, self.res, self.margin = map_size, resolution, margin
        self.jitter, self.reach, self.patience, self.seed = jitter, reach, patience, seed
        for name in ("corners", "current", "sense", "held_steps"):
            self.register_buffer(name, None)

    def _start(self, td: TensorDictBase, new: torch.Tensor) -> None:
        b, dev = new.shape[0], new.device
        if self.current is None or self.current.shape[0] != b:
            self.corners = torch.zeros(b, 4, 2, device=dev)
            self.current = torch.zeros(b, dtype=torch.long, device=dev)
            self.sense = torch.ones(b, dtype=torch.long, device=dev)
            self.held_steps = torch.zeros(b, dtype=torch.long, device=dev)
            new = torch.ones_like(new)
        u = hashed_uniform(self.seed, td[keys.EPISODE_INDEX], torch.zeros_like(new, dtype=
                                                                             torch.long), 10)
        half = (self.m / 2 - self.margin) * self.res
        base = torch.tensor(_CORNERS, device=dev) * half
        corners = td[keys.POSE][:, None, :2] + base * (1 - self.jitter * u[:, :8].view(b, 4, 2))
        self.corners = torch.where(new[:, None, None], corners, self.corners)
        self.current = torch.where(new, (u[:, 8] * 4).long().clamp_max(3), self.current)
        self.sense = torch.where(new, torch.where(u[:, 9] < 0.5, 1, 3), self.sense)
        self.held_steps = torch.where(new, 0, self.held_steps)

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        new = td[keys.EPISODE_STEPS].reshape(-1) == 0
        self._start(td, new)
        rows = torch.arange(new.shape[0], device=new.device)
        target = self.corners[rows, self.current]
        near = (target - td[keys.POSE][:, :2]).norm(dim=-1) < self.reach
        advance = ~new & (near | (self.held_steps >= self.patience))
        self.current = torch.where(advance, (self.current + self.sense) % 4, self.current)
        self.held_steps = torch.where(advance, 0, self.held_steps + 1)
        target = self.corners[rows, self.current]
        frac = ((target - td[keys.MAP_ORIGIN]) / (self.m * self.res)).flip(-1)
        return td.set(keys.GOAL, frac.clamp(0.0, 1.0))
