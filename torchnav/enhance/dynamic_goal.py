"""``DynamicGoalSelection``: hold the current goal until it is reached or unreachable.

The policy's latest proposal (``goal_world`` written once per high-level step) goes
into a goal collector; the goal handed to the planner switches to the collected one
only when the planner's distance to the current goal (``goal_distance``) is below
``reached`` metres, or has been infinite (no path in the map) or above
``unreachable`` metres for ``patience`` consecutive low-level steps. An inverse
transform: put it after ``LocalPlanner`` in the Compose so it runs before the planner.
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.reset_mask import reset_mask
from torchnav.stateful import StatefulTransform


class DynamicGoalSelection(StatefulTransform):
    """Goal collector with reached/unreachable switching; see the module doc.

    Args:
        reached: planner distance (m) below which the current goal counts as reached.
        unreachable: planner distance (m) above which the goal counts as unreachable
            (infinite distances always do).
        patience: consecutive unreachable low-level steps before switching.

    Per-env state (buffers): ``goal`` (B, 2) the goal handed to the planner, ``held``
    (B,) whether one is held, ``unreachable_steps`` (B,) its unreachable steps in a row.

    Examples:
        >>> import torch
        >>> from tensordict import TensorDict
        >>> dgs = DynamicGoalSelection(patience=2)
        >>> td = lambda g, d: TensorDict({"goal_world": torch.tensor([g]),
        ...                               "goal_distance": torch.tensor([d])}, [1])
        >>> dgs.inv(td([1.0, 1.0], float("inf")))["goal_world"].tolist()  # first goal: taken
        [[1.0, 1.0]]
        >>> dgs.inv(td([5.0, 5.0], 3.0))["goal_world"].tolist()  # on the way: kept
        [[1.0, 1.0]]
        >>> dgs.inv(td([5.0, 5.0], 0.2))["goal_world"].tolist()  # reached: switch
        [[5.0, 5.0]]
    """

    def __init__(self, reached: float = 0.5, unreachable: float = math.inf, patience: int = 10):
        if patience < 1 or reached < 0:
            raise ValueError(f"patience={patience} must be >= 1 and reached={reached} >= 0")
        super().__init__(in_keys_inv=[keys.GOAL_WORLD], out_keys_inv=[keys.GOAL_WORLD])
        self.reached, self.unreachable, self.patience = reached, unreachable, patience
        for name in ("goal", "held", "unreachable_steps"):
            self.register_buffer(name, None)

    def _ensure(self, b: int, device) -> None:
        if self.held is None or self.held.shape[0] != b:
            self.goal = torch.empty(b, 2, device=device)
            self.held = torch.empty(b, dtype=torch.bool, device=device)
            self.unreachable_steps = torch.empty(b, dtype=torch.long, device=device)
            self._restart(torch.ones(b, dtype=torch.bool, device=device))

    def _restart(self, mask: torch.Tensor) -> None:
        """Give the envs in ``mask`` (B,) a fresh collector's state (no goal held)."""
        self.held = self.held & ~mask
        self.goal = torch.where(mask[:, None], 0.0, self.goal)
        self.unreachable_steps = torch.where(mask, 0, self.unreachable_steps)

    def _inv_call(self, td: TensorDictBase) -> TensorDictBase:
        proposal = td[keys.GOAL_WORLD]
        self._ensure(proposal.shape[0], proposal.device)
        d = td.get(keys.GOAL_DISTANCE, torch.full(proposal.shape[:1], math.inf,
                                                  device=proposal.device)).reshape(-1)
        bad = ~torch.isfinite(d) | (d > self.unreachable)
        steps = torch.where(bad & self.held, self.unreachable_steps + 1, 0)
        switch = ~self.held | (d < self.reached) | (steps >= self.patience)
        self.goal = torch.where(switch[:, None], proposal, self.goal)
        self.unreachable_steps = torch.where(switch, 0, steps)
        self.held = torch.ones_like(self.held)
        return td.set(keys.GOAL_WORLD, self.goal.clone())

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        b = tensordict_reset.batch_size[0]
        self._ensure(b, tensordict_reset.device)
        self._restart(reset_mask(tensordict, tensordict_reset))
        return tensordict_reset
