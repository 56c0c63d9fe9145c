"""``UntrapHelper`` (Stubborn): rule-based escape when forward moves keep failing.

A forward move that advanced less than ``collision_threshold`` (0.20 m) counts as
blocked; a forward move that advanced resets the count. Once ``block_threshold``
(10; NaviFormer uses 3) blocked moves have piled up, the helper replaces the planner's
action: a turn if the last action was forward, otherwise forward, until a forward move
gets through. The turn direction alternates from one trap event to the next. A stop
is never overridden. An inverse transform: put it before ``LocalPlanner`` in the
Compose so it runs after the planner on the way down.

>>> import torch
>>> from torchrl.envs import TransformedEnv
>>> from torchnav.sim.env import ObjectNavEnv
>>> env = TransformedEnv(ObjectNavEnv("val_mini"), UntrapHelper(block_threshold=3))
>>> td = env.reset()
>>> for _ in range(40):  # always "forward": against a wall the helper turns away
...     td = env.step_mdp(env.step(td.set("action", torch.ones(1, dtype=torch.long))))
>>> bool(td["path_length"] > 1.0)
True
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from torchrl.envs.transforms import Transform

from torchnav import keys
from torchnav.reset_mask import reset_mask
from torchnav.sim.env import FORWARD, LEFT, RIGHT, STOP


class UntrapHelper(Transform):
    """Stubborn's untrap rule as an inverse action transform; see the module doc."""

    def __init__(self, block_threshold: int = 10, collision_threshold: float = 0.20):
        if block_threshold < 1:
            raise ValueError(f"block_threshold={block_threshold} must be >= 1")
        super().__init__(in_keys_inv=[keys.ACTION], out_keys_inv=[keys.ACTION])
        self.block_threshold, self.collision_threshold = block_threshold, collision_threshold
        self.state: dict[str, torch.Tensor] = {}

    def _ensure(self, b: int, device) -> None:
        if not self.state or self.state["count"].shape[0] != b:
            self.state = {"count": torch.zeros(b, dtype=torch.long, device=device),
                          "turn": torch.full((b,), RIGHT, dtype=torch.long, device=device),
                          "last_action": torch.zeros(b, dtype=torch.long, device=device),
                          "last_pose": torch.full((b, 3), math.nan, device=device)}

    def _inv_call(self, td: TensorDictBase) -> TensorDictBase:
        pose, action = td[keys.POSE], td[keys.ACTION].reshape(-1)
        self._ensure(pose.shape[0], pose.device)
        s = self.state
        tried = (s["last_action"] == FORWARD) & torch.isfinite(s["last_pose"][:, 0])
        moved = (pose[:, :2] - s["last_pose"][:, :2]).norm(dim=-1) >= self.collision_threshold
        count = torch.where(tried & ~moved, s["count"] + 1,
                            torch.where(tried & moved, 0, s["count"]))
        event = (count == self.block_threshold) & (s["count"] < self.block_threshold)
        s["turn"] = torch.where(event, LEFT + RIGHT - s["turn"], s["turn"])
        s["count"] = count
        trapped = (count >= self.block_threshold) & (action != STOP)
        escape = torch.where(s["last_action"] == FORWARD, s["turn"], FORWARD)
        s["last_pose"] = pose.clone()
        return td.set(keys.ACTION, torch.where(trapped, escape, action).view_as(td[keys.ACTION]))

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        self.state["last_action"] = tensordict[keys.ACTION].reshape(-1).clone()
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        pose = tensordict_reset[keys.POSE]
        self._ensure(pose.shape[0], pose.device)
        mask = reset_mask(tensordict, tensordict_reset)
        s = self.state
        s["count"] = torch.where(mask, 0, s["count"])
        s["last_action"] = torch.where(mask, STOP, s["last_action"])
        s["last_pose"] = torch.where(mask[:, None], math.nan, s["last_pose"])
        return tensordict_reset
