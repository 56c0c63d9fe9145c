"""``MacroStep``: one high-level step = up to K low-level steps of the chain before it.

Placed after the low-level chain (render, detect, map, planner and the test-time
transforms), it repeats the env step with the same high-level action (the long-term
goal) ``steps`` times (25: SemExp's goal step), so the planner and the test-time
transforms run every low-level step on fresh observations. It stops early once every
env is done; an env whose episode ends stays frozen (ObjectNavEnv takes no step after
done) and its reward stops counting. Rewards are summed over executed low-level
steps; ``macro_steps`` reports how many each env executed. Transforms after it run
once per high-level step.

TorchRL 0.15 ships ``ClosedLoopMultiAction``, which does the same for a controller
*module*; torchnav's inner loop is made of env transforms with per-env buffers
(collision maps, goal collectors, trap counters), and that class runs its controller
on the sub-batch of live envs, which would misalign those buffers, so torchnav keeps
this small transform instead.

>>> from torchrl.envs import TransformedEnv, Compose
>>> from torchnav.sim.env import ObjectNavEnv
>>> from torchnav.sim.render_rgbd import RenderRGBD
>>> from torchnav.perception.semantic_map import SemanticMap
>>> from torchnav.nav.local_planner import LocalPlanner
>>> env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2), Compose(
...     RenderRGBD(), SemanticMap(semantic_key="semantic_gt"), LocalPlanner(),
...     MacroStep(steps=5)))
>>> td = env.reset()
>>> td = env.step(td.set("goal_world", td["pose"][:, :2] + 3.0))
>>> td["next", "macro_steps"].tolist(), td["next", "episode_steps"].tolist()
([5, 5], [5, 5])
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs.transforms import Transform

from torchnav import keys


class MacroStep(Transform):
    """Repeat the low-level chain up to ``steps`` times per step; see the module doc."""

    def __init__(self, steps: int = 25, reward_key: str = "reward"):
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
            raise ValueError(f"steps={steps!r} must be a positive int")
        super().__init__(in_keys=[], out_keys=[keys.MACRO_STEPS])
        self.steps, self.reward_key = steps, reward_key
        self._total: torch.Tensor | None = None
        self._start: torch.Tensor | None = None

    def _inv_call(self, td: TensorDictBase) -> TensorDictBase:
        parent = self.parent
        self._start = td[keys.EPISODE_STEPS].clone()
        self._total = None
        cur = td
        for _ in range(self.steps - 1):
            out = parent.step(cur)
            nxt = out["next"]
            self._add(cur, nxt)
            cur = out.exclude("next").update(nxt)
            if bool(nxt["done"].all()):
                break
        return cur

    def _add(self, td: TensorDictBase, nxt: TensorDictBase) -> None:
        reward = nxt[self.reward_key]
        live = ~td["done"].reshape(reward.shape[0], *([1] * (reward.dim() - 1)))
        add = torch.where(live, reward, torch.zeros_like(reward))
        self._total = add if self._total is None else self._total + add

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        self._add(tensordict, next_tensordict)
        next_tensordict.set(self.reward_key, self._total)
        steps = next_tensordict[keys.EPISODE_STEPS] - self._start
        return next_tensordict.set(keys.MACRO_STEPS, steps)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        steps = tensordict_reset[keys.EPISODE_STEPS]
        return tensordict_reset.set(keys.MACRO_STEPS, torch.zeros_like(steps))

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        observation_spec[keys.MACRO_STEPS] = Unbounded(
            observation_spec.shape, dtype=torch.int64, device=observation_spec.device)
        return observation_spec
