"""``MacroStep``: one high-level step = up to K low-level steps of the inner closed loop.

It wraps the low-level env (ObjectNavEnv with render, detect, map, planner and the
test-time transforms) and repeats its step with the same high-level action (the
long-term goal in ``goal_world``) ``steps`` times (25: SemExp's goal step), so the
planner and the test-time transforms run every low-level step on fresh
observations. It stops early once every env is done; an env whose episode ends stays
frozen (ObjectNavEnv takes no step after done) and its reward stops counting.
Rewards are summed over executed low-level steps; ``macro_steps`` reports how many
each env executed. Transforms on top of it run once per high-level step.

Why an env and not a transform: TorchRL 0.15 ships ``MultiAction`` and
``ClosedLoopMultiAction``, which step ``transform.parent``; that parent is rebuilt from
shallow *clones* of the transforms before it, so a stateful transform (the map's
window and origin, collision maps, goal collectors, trap counters) would keep two
diverging copies of its state. ``ClosedLoopMultiAction`` also runs its controller on
the sub-batch of live envs, misaligning per-env buffers. Wrapping the low-level env
steps the original transforms.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Unbounded
from torchrl.envs import EnvBase

from torchnav import keys
from torchnav.row_reset_env import merged_rows


class MacroStep(EnvBase):
    """Repeat the wrapped env's step up to ``steps`` times per step; see the module doc.

    Args:
        env: the low-level env; it must write ``episode_steps`` (``macro_steps`` is
            the difference over one step).
        steps: low-level steps per high-level step (a positive int).
        reward_key: the reward entry summed over the executed low-level steps.

    A NaN or infinite floating action (``goal_world``) of an env still running is
    refused by name before any low-level step.

    Examples:
        >>> from torchrl.envs import TransformedEnv, Compose
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> from torchnav.sim.render_rgbd import RenderRGBD
        >>> from torchnav.perception.semantic_map import SemanticMap
        >>> from torchnav.nav.local_planner import LocalPlanner
        >>> low = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2), Compose(
        ...     RenderRGBD(), SemanticMap(semantic_key="semantic_gt"), LocalPlanner()))
        >>> env = MacroStep(low, steps=5)
        >>> td = env.reset()
        >>> td = env.step(td.set("goal_world", td["pose"][:, :2] + 3.0))
        >>> td["next", "macro_steps"].tolist(), td["next", "episode_steps"].tolist()
        ([5, 5], [5, 5])
    """

    def __init__(self, env: EnvBase, steps: int = 25, reward_key: str = "reward"):
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
            raise ValueError(f"steps={steps!r} must be a positive int")
        super().__init__(device=env.device, batch_size=env.batch_size)
        self.env, self.steps, self.summed_key = env, steps, reward_key
        self._last: TensorDictBase | None = None
        obs = env.full_observation_spec.clone()
        obs[keys.MACRO_STEPS] = Unbounded(env.batch_size, dtype=torch.int64, device=env.device)
        self.full_observation_spec = obs
        self.full_action_spec = env.full_action_spec.clone()
        self.full_state_spec = env.full_state_spec.clone()
        self.full_reward_spec = env.full_reward_spec.clone()
        self.full_done_spec = env.full_done_spec.clone()

    @property
    def batch_locked(self) -> bool:
        return True

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        # read before the inner reset, which takes "_reset" out of ``tensordict``
        partial = None if tensordict is None else tensordict.get("_reset", None)
        out = self.env.reset(tensordict)
        # what the inner env saw last, whatever the transforms above keep: the reset envs'
        # new observation (a partial reset returns zeros for the others), the rest as before
        if self._last is None or partial is None or bool(partial.all()):
            self._last = out.clone(False)
        else:
            last = self._last.keys(True, True)
            common = [k for k in out.keys(True, True) if k in last]
            mask = partial.reshape(self.batch_size)
            kept = merged_rows(mask, out.select(*common), self._last.select(*common))
            self._last = out.clone(False).update(kept)
        return out.set(keys.MACRO_STEPS, torch.zeros_like(out[keys.EPISODE_STEPS]))

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self._last is None:
            raise RuntimeError("MacroStep: reset() before step()")
        actions = tensordict.select(*self.env.action_keys)
        self._check_finite(actions)
        cur, total, nxt = self._last.clone(False).update(actions), None, None
        start = cur[keys.EPISODE_STEPS]
        for _ in range(self.steps):
            nxt = self.env.step(cur)["next"]
            reward = nxt[self.summed_key]
            live = ~cur["done"].reshape(reward.shape[0], *([1] * (reward.dim() - 1)))
            add = torch.where(live, reward, torch.zeros_like(reward))
            total = add if total is None else total + add
            if bool(nxt["done"].all()):
                break
            cur = nxt.clone(False).update(actions)
        self._last = nxt
        out = nxt.clone(False).set(self.summed_key, total)
        return out.set(keys.MACRO_STEPS, out[keys.EPISODE_STEPS] - start)

    def _check_finite(self, actions: TensorDictBase) -> None:
        """Refuse a NaN or infinite action (e.g. ``goal_world``) of a live env by name."""
        live = ~self._last["done"].reshape(self.batch_size[0])
        for key, value in actions.items(True, True):
            if not value.is_floating_point():
                continue
            bad = live & ~torch.isfinite(value.reshape(live.shape[0], -1)).all(-1)
            if bool(bad.any()):
                i = int(torch.nonzero(bad)[0])
                name = key if isinstance(key, str) else ".".join(key)
                raise ValueError(f"{name}={value[i].tolist()} in env {i}: must be finite "
                                 "(a NaN or infinite action)")

    def _set_seed(self, seed: int | None) -> None:
        self.env.set_seed(seed)
