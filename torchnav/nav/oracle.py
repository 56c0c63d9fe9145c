"""Oracle agent: follows the episode's geodesic distance field and stops in the region.

It reads the env's privileged distance field, so it is a check of the benchmark (every
episode solvable, metrics agreeing with geometry), not a navigation method.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from torchnav import keys
from torchnav.sim.env import FORWARD, LEFT, RIGHT, STOP, ObjectNavEnv


class GeodesicOracle(TensorDictModuleBase):
    """Greedy shortest-path follower over the reachable headings (batched).

    For each heading (12 with 30 degree turns) it scores the field one forward step
    ahead (inf if blocked); it moves forward when the current heading scores best,
    otherwise turns toward the best heading, and calls stop once the agent stands in the
    success region.

    Args:
        env: the env whose true pose, grids and goal distance field it reads (the
            ``tensordict`` it is called on only receives ``action``).

    Examples:
        >>> env = ObjectNavEnv("val_mini", num_envs=2)
        >>> td = GeodesicOracle(env)(env.reset())
        >>> td["action"].shape
        torch.Size([2])
    """

    in_keys = [keys.POSE]
    out_keys = [keys.ACTION]

    def __init__(self, env: ObjectNavEnv):
        super().__init__()
        self.env = env
        n_turns = round(2 * torch.pi / env.turn)
        order = [0]
        for k in range(1, n_turns // 2 + 1):
            order += [k, -k] if k < n_turns - k else [k]
        self.register_buffer("offsets", torch.tensor(order, dtype=torch.long, device=env.device))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        env = self.env
        pose, storey = env.pose_true, env.storey
        xy = pose[:, :2]
        here = env._lookup(env.field, xy[:, None], storey, float("inf"))[:, 0]
        yaws = pose[:, 2:3] + self.offsets[None].float() * env.turn
        step = env.forward_step * torch.stack([torch.cos(yaws), torch.sin(yaws)], -1)
        targets = xy[:, None] + step
        free = env._free(xy[:, None].expand_as(targets), targets, storey)
        score = env._lookup(env.field, targets, storey, float("inf"))
        score = torch.where(free, score, torch.full_like(score, float("inf")))
        best = self.offsets[score.argmin(-1)]
        action = torch.where(best == 0, FORWARD, torch.where(best > 0, LEFT, RIGHT))
        action = torch.where(here <= 0.0, torch.full_like(action, STOP), action)
        tensordict.set(keys.ACTION, action)
        return tensordict
