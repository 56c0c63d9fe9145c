"""``RandomGoal``: a uniformly random long-term goal every high-level step (baseline)."""

from __future__ import annotations

from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from torchnav import keys
from torchnav.nav.hashed_uniform import hashed_uniform


class RandomGoal(TensorDictModuleBase):
    """Goal uniform in [0, 1]^2 of the local map, seeded per (episode, step).

    Args:
        seed: seed of the goals; the same (seed, episode, step) gives the same goal.

    Examples:
        >>> import torch
        >>> from tensordict import TensorDict
        >>> td = TensorDict({"episode_index": torch.tensor([0, 1]),
        ...                  "episode_steps": torch.tensor([0, 0])}, [2])
        >>> goal = RandomGoal(seed=0)(td)["goal"]
        >>> goal.shape, torch.equal(goal, RandomGoal(seed=0)(td.clone())["goal"])
        (torch.Size([2, 2]), True)
    """

    def __init__(self, seed: int = 0):
        super().__init__()
        self.in_keys = [keys.EPISODE_INDEX, keys.EPISODE_STEPS]
        self.out_keys = [keys.GOAL]
        self.seed = seed

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        u = hashed_uniform(self.seed, td[keys.EPISODE_INDEX], td[keys.EPISODE_STEPS], 2)
        return td.set(keys.GOAL, u)
