"""``UntrapHelper`` (Stubborn): rule-based escape when forward moves keep failing.

A forward move that advanced less than ``collision_threshold`` (0.20 m) counts as
blocked; a forward move that advanced resets the count. Once ``block_threshold``
(10; NaviFormer uses 3) blocked moves have piled up, the helper replaces the planner's
action: a turn if the last action was forward, otherwise forward, until a forward move
gets through. The turn direction alternates from one trap event to the next. A stop
is never overridden. An inverse transform: put it before ``LocalPlanner`` in the
Compose so it runs after the planner on the way down.
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.reset_mask import reset_mask
from torchnav.sim.env import FORWARD, LEFT, RIGHT, STOP
from torchnav.stateful import StatefulTransform


class UntrapHelper(StatefulTransform):
    """Stubborn's untrap rule as an inverse action transform; see the module doc.

    Args:
        block_threshold: blocked forward moves in a row that make a trap event.
        collision_threshold: a forward move advancing less than this (m) is blocked.

    Per-env state (buffers): ``count`` (B,) blocked forward moves in a row, ``turn``
    (B,) the escape turn of the current trap event, ``last_action`` (B,) the action
    executed last, ``last_pose`` (B, 3) the pose before it (NaN after a reset).

    Examples:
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

    def __init__(self, block_threshold: int = 10, collision_threshold: float = 0.20):
        if block_threshold < 1:
            raise ValueError(f"block_threshold={block_threshold} must be >= 1")
        super().__init__(in_keys_inv=[keys.ACTION], out_keys_inv=[keys.ACTION])
        self.block_threshold, self.collision_threshold = block_threshold, collision_threshold
        for name in ("count", "turn", "last_action", "last_pose"):
            self.register_buffer(name, None)

    def _ensure(self, b: int, device) -> None:
        if self.count is None or self.count.shape[0] != b:
            for name in ("count", "turn", "last_action"):
                setattr(self, name, torch.empty(b, dtype=torch.long, device=device))
            self.last_pose = torch.empty(b, 3, device=device)
            self._restart(torch.ones(b, dtype=torch.bool, device=device))

    def _restart(self, mask: torch.Tensor) -> None:
        """Give the envs in ``mask`` (B,) a fresh helper's state."""
        self.count = torch.where(mask, 0, self.count)
        self.turn = torch.where(mask, RIGHT, self.turn)
        self.last_action = torch.where(mask, STOP, self.last_action)
        self.last_pose = torch.where(mask[:, None], math.nan, self.last_pose)

    def _inv_call(self, td: TensorDictBase) -> TensorDictBase:
        pose, action = td[keys.POSE], td[keys.ACTION].reshape(-1)
        self._ensure(pose.shape[0], pose.device)
        tried = (self.last_action == FORWARD) & torch.isfinite(self.last_pose[:, 0])
        moved = (pose[:, :2] - self.last_pose[:, :2]).norm(dim=-1) >= self.collision_threshold
        count = torch.where(tried & ~moved, self.count + 1,
                            torch.where(tried & moved, 0, self.count))
        event = (count == self.block_threshold) & (self.count < self.block_threshold)
        self.turn = torch.where(event, LEFT + RIGHT - self.turn, self.turn)
        self.count = count
        trapped = (count >= self.block_threshold) & (action != STOP)
        escape = torch.where(self.last_action == FORWARD, self.turn, FORWARD)
        self.last_pose = pose.clone()
        return td.set(keys.ACTION, torch.where(trapped, escape, action).view_as(td[keys.ACTION]))

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        self.last_action = tensordict[keys.ACTION].reshape(-1).clone()
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        pose = tensordict_reset[keys.POSE]
        self._ensure(pose.shape[0], pose.device)
        self._restart(reset_mask(tensordict, tensordict_reset))  # as in a fresh slot
        return tensordict_reset
