"""``TraceRecorder``: per-low-level-step episode traces, written inside the env chain.

Each env writes its distance to the goal's success region and its path length into a
(B, max_steps + 1) buffer at its step counter, and remembers whether the goal category
has appeared in its semantic map (when the chain has one). Inside a ``MacroStep``
chain it runs every low-level step, so the runner gets full traces for the dynamic
metrics even though it only sees every 25th step. No Python work per env and step.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.categories import GOAL_CATEGORIES
from torchnav.map_channels import category_channel, env_planes
from torchnav.reset_mask import reset_mask
from torchnav.stateful import StatefulTransform


class TraceRecorder(StatefulTransform):
    """Record distance and path length per step, and whether the goal was mapped.

    Args:
        max_steps: the env's episode step limit; traces hold ``max_steps + 1`` entries.

    Its state (buffers, allocated on the first reset): ``distance`` and ``path`` (B,
    max_steps + 1), the trace so far of the episode each env is running, and ``seen``
    (B,) whether its goal category has reached the map.

    Examples:
        >>> from torchrl.envs import TransformedEnv
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> rec = TraceRecorder(max_steps=10)
        >>> env = TransformedEnv(ObjectNavEnv("val_mini", max_steps=10), rec)
        >>> _ = env.rollout(3)
        >>> rec.path.shape, bool(rec.distance[0, 0] > 0)
        (torch.Size([1, 11]), True)
    """

    def __init__(self, max_steps: int = 500):
        if max_steps < 1:
            raise ValueError(f"max_steps={max_steps} must be >= 1")
        super().__init__(in_keys=[keys.DISTANCE_TO_GOAL, keys.PATH_LENGTH], out_keys=[])
        self.max_steps = max_steps
        for name in ("distance", "path", "seen"):
            self.register_buffer(name, None)

    def _record(self, td: TensorDictBase, mask: torch.Tensor | None) -> None:
        b, t_max = td.batch_size[0], self.max_steps + 1
        dev = td.device
        if self.distance is None or self.distance.shape != (b, t_max):
            self.distance = torch.zeros(b, t_max, device=dev)
            self.path = torch.zeros(b, t_max, device=dev)
            self.seen = torch.zeros(b, dtype=torch.bool, device=dev)
        rows = torch.arange(b, device=dev)
        steps = td[keys.EPISODE_STEPS].clamp_max(t_max - 1)
        if mask is not None:  # an episode's trace starts as in a fresh recorder
            self.seen &= ~mask
            self.distance[mask] = 0.0
            self.path[mask] = 0.0
        self.distance[rows, steps] = td[keys.DISTANCE_TO_GOAL]
        self.path[rows, steps] = td[keys.PATH_LENGTH]
        if keys.LOCAL_MAP in td:  # only the envs that have not seen it yet need a look
            todo = (~self.seen).nonzero()[:, 0]
            ids = torch.tensor(GOAL_CATEGORIES, device=dev)[td[keys.GOAL_CATEGORY][todo]]
            cat = env_planes(td[keys.LOCAL_MAP], todo, category_channel(ids))
            self.seen[todo] = cat.flatten(1).amax(1) > 0

    def _call(self, next_td: TensorDictBase) -> TensorDictBase:
        self._record(next_td, None)
        return next_td

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        self._record(tensordict_reset, reset_mask(tensordict, tensordict_reset))
        return tensordict_reset
