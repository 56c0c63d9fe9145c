"""``ObjectNavReward``: the study's two reward designs, as a transform over the macro step.

* type 1 = ``a1`` * explored-area gain (m^2) + ``a2`` * geodesic progress (m) toward
  the goal's success region;
* type 2 = ``a1`` * explored-area gain + ``a3`` on success - ``a4`` per low-level step.

Defaults are SemExp's: 0.02 per m^2 explored and 0.1 per metre of progress; the
success bonus (2.5) and step penalty (0.001 per low-level step, 0.025 per 25-step goal
step) follow SemExp's scale of a few units per episode. The gain and progress are the
differences between the observation a step starts from and the one it ends on, so
the transform holds no state: put it on top of ``MacroStep`` and it rewards one
high-level step at a time (``macro_steps`` counts its low-level steps). Progress reads
the privileged ``distance_to_goal``; where either end is not finite (an unreachable
cell), it counts 0.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs.transforms import Transform

from torchnav import keys

REWARD_TYPES = ("type1", "type2")


class ObjectNavReward(Transform):
    """Write ``reward`` (B, 1) of reward design ``kind``; see the module doc.

    Args:
        kind: the reward design, ``"type1"`` or ``"type2"``.
        exploration: ``a1``, reward per m^2 of explored-area gain (both types).
        progress: ``a2``, reward per metre of geodesic progress (type 1).
        success: ``a3``, bonus of a successful step (type 2).
        step_penalty: ``a4``, penalty per low-level step (type 2).

    Examples:
        >>> from tensordict import TensorDict
        >>> r = ObjectNavReward("type1")
        >>> cur = TensorDict({"explored_area": torch.tensor([10.0]),
        ...                   "distance_to_goal": torch.tensor([5.0])}, [1])
        >>> nxt = TensorDict({"explored_area": torch.tensor([20.0]),
        ...                   "distance_to_goal": torch.tensor([3.0]),
        ...                   "success": torch.tensor([False]),
        ...                   "macro_steps": torch.tensor([25])}, [1])
        >>> round(r.reward(cur, nxt).item(), 3)  # 0.02 * 10 m^2 + 0.1 * 2 m
        0.4
        >>> round(ObjectNavReward("type2").reward(cur, nxt).item(), 3)  # 0.2 - 0.001 * 25
        0.175
    """

    def __init__(self, kind: str = "type1", exploration: float = 0.02, progress: float = 0.1,
                 success: float = 2.5, step_penalty: float = 0.001):
        if kind not in REWARD_TYPES:
            raise ValueError(f"reward kind={kind!r} is unknown; allowed: {list(REWARD_TYPES)}")
        super().__init__(in_keys=[keys.EXPLORED_AREA, keys.DISTANCE_TO_GOAL],
                         out_keys=["reward"])
        self.kind = kind
        self.a1, self.a2, self.a3, self.a4 = exploration, progress, success, step_penalty

    def reward(self, td: TensorDictBase, next_td: TensorDictBase) -> torch.Tensor:
        """Return (B,) the reward of the step from ``td`` to ``next_td``."""
        r = self.a1 * (next_td[keys.EXPLORED_AREA] - td[keys.EXPLORED_AREA])
        if self.kind == "type1":
            d0, d1 = td[keys.DISTANCE_TO_GOAL], next_td[keys.DISTANCE_TO_GOAL]
            ok = torch.isfinite(d0) & torch.isfinite(d1)
            return r + self.a2 * torch.where(ok, d0 - d1, torch.zeros_like(d0))
        steps = next_td[keys.MACRO_STEPS].to(r.dtype)
        return r + self.a3 * next_td[keys.SUCCESS].to(r.dtype) - self.a4 * steps

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        r = self.reward(tensordict, next_tensordict)
        return next_tensordict.set("reward", r.reshape(*next_tensordict.batch_size, 1))

    def transform_reward_spec(self, reward_spec: Composite) -> Composite:
        reward_spec["reward"] = Unbounded((*reward_spec.shape, 1), device=reward_spec.device)
        return reward_spec
