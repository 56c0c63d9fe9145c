"""TraceRecorder: ``seen`` is whether the goal category has been in the map since the
episode's reset (looked up only for the envs that have not seen it yet)."""

import torch
from tensordict import TensorDict

from torchnav import keys
from torchnav.categories import GOAL_CATEGORIES
from torchnav.eval.trace_recorder import TraceRecorder
from torchnav.map_channels import category_channel


def _td(goal: list[int], mapped: list[bool], steps: int) -> TensorDict:
    b = len(goal)
    lm = torch.zeros(b, 20, 8, 8, dtype=torch.uint8)
    for i, (g, on) in enumerate(zip(goal, mapped, strict=True)):
        other = category_channel(GOAL_CATEGORIES[(g + 1) % len(GOAL_CATEGORIES)])
        lm[i, other, 2, 2] = 1  # another category is always in the map
        lm[i, category_channel(GOAL_CATEGORIES[g]), 3, 4] = int(on)
    return TensorDict({keys.LOCAL_MAP: lm, keys.GOAL_CATEGORY: torch.tensor(goal),
                       keys.EPISODE_STEPS: torch.full((b,), steps),
                       keys.DISTANCE_TO_GOAL: torch.ones(b), keys.PATH_LENGTH: torch.zeros(b)},
                      [b])


def test_seen_accumulates_per_episode_and_restarts_at_a_reset():
    rec = TraceRecorder(max_steps=10)
    goal = [0, 1, 2]
    rec._reset(TensorDict({}, [3]), _td(goal, [False, False, False], 0))
    assert rec.seen.tolist() == [False, False, False]
    rec._call(_td(goal, [True, False, False], 1))
    rec._call(_td(goal, [False, False, True], 2))  # once seen, seen for the episode
    assert rec.seen.tolist() == [True, False, True]
    reset = TensorDict({"_reset": torch.tensor([[True], [False], [False]])}, [3])
    rec._reset(reset, _td(goal, [False, False, False], 0))
    assert rec.seen.tolist() == [False, False, True]
    rec._call(_td(goal, [False, True, False], 1))
    assert rec.seen.tolist() == [False, True, True]
