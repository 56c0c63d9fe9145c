"""``GoalToWorld``: the policy's long-term goal in map coordinates -> world coordinates.

Policies name their goal as a (row, col) fraction in [0, 1]^2 of the local map
(``goal``, SemExp's convention); the map window moves, so the inner loop holds the goal
in world coordinates (``goal_world``). Put it after ``MacroStep`` so it runs once per
high-level step.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite
from torchrl.envs.transforms import Transform

from torchnav import keys


def goal_world(goal: torch.Tensor, origin: torch.Tensor, map_size: int, resolution: float
               ) -> torch.Tensor:
    """Return (B, 2) world x, y of the centre of the map cell that ``goal`` (B, 2) names."""
    cell = (goal.clamp(0, 1) * map_size).floor().clamp_max(map_size - 1)
    return origin + (cell.flip(-1) + 0.5) * resolution


class GoalToWorld(Transform):
    """Inverse transform ``goal`` -> ``goal_world``; see the module doc.

    Args:
        map_size: side of the local map, cells.
        resolution: metres per local-map cell.

    Examples:
        >>> from tensordict import TensorDict
        >>> t = GoalToWorld(map_size=4, resolution=0.5)
        >>> td = TensorDict({"goal": torch.tensor([[0.5, 0.25]]),
        ...                  "local_map_origin": torch.tensor([[10.0, 20.0]])}, [1])
        >>> t.inv(td)["goal_world"].tolist()  # x from the column (1), y from the row (2)
        [[10.75, 21.25]]
    """

    def __init__(self, map_size: int = 240, resolution: float = 0.05):
        super().__init__(in_keys_inv=[keys.GOAL], out_keys_inv=[keys.GOAL_WORLD])
        self.m, self.res = map_size, resolution

    def _inv_call(self, td: TensorDictBase) -> TensorDictBase:
        goal = td[keys.GOAL]
        if not bool(((goal >= 0) & (goal <= 1)).all()):
            raise ValueError(f"goal={goal.tolist()}: goals are (row, col) fractions of the "
                             "local map, each in [0, 1]")
        return td.set(keys.GOAL_WORLD, goal_world(goal, td[keys.MAP_ORIGIN], self.m, self.res))

    def transform_input_spec(self, input_spec: Composite) -> Composite:
        input_spec = input_spec.clone()
        actions = input_spec["full_action_spec"]
        del actions[keys.GOAL_WORLD]
        actions[keys.GOAL] = Bounded(0.0, 1.0, (*input_spec.shape, 2), device=input_spec.device)
        return input_spec
