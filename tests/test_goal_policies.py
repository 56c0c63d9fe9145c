"""Heuristic goal policies: corner rotation, least-explored corner, frontier selection rules,
random baseline."""

import pytest
import torch
from tensordict import TensorDict

from torchnav import keys
from torchnav.chains import goal_policy
from torchnav.nav.candidate_goal import CandidateGoal, corner_candidates
from torchnav.nav.corner_goal import CornerGoal
from torchnav.nav.frontier_goal import FrontierGoal, frontier_map
from torchnav.nav.random_goal import RandomGoal
from torchnav.nav.unexplored_corner_goal import UnexploredCornerGoal


def _corner_td(xy, steps):
    return TensorDict({keys.POSE: torch.tensor([[xy[0], xy[1], 0.0]]),
                       keys.MAP_ORIGIN: torch.zeros(1, 2),
                       keys.EPISODE_INDEX: torch.tensor([5]),
                       keys.EPISODE_STEPS: torch.tensor([steps])}, [1])


def test_corner_goal_visits_the_four_corners_in_turn():
    pol = CornerGoal(map_size=240, jitter=0.0, patience=100)
    goal = pol(_corner_td((6.0, 6.0), 0))[keys.GOAL][0]
    seen = [tuple(goal.round(decimals=2).tolist())]
    for _ in range(4):
        world = goal.flip(-1) * 12.0  # the agent walks onto the goal
        goal = pol(_corner_td(world.tolist(), 25))[keys.GOAL][0]
        seen.append(tuple(goal.round(decimals=2).tolist()))
    assert len(set(seen[:4])) == 4 and seen[4] == seen[0]
    for g in seen:
        assert all(v < 0.1 or v > 0.9 for v in g)


def test_corner_goal_moves_on_after_patience():
    pol = CornerGoal(patience=2)
    first = pol(_corner_td((6.0, 6.0), 0))[keys.GOAL].clone()
    goals = [pol(_corner_td((6.0, 6.0), 25 * k))[keys.GOAL] for k in (1, 2, 3)]
    assert torch.equal(goals[0], first) and not torch.equal(goals[2], first)


def test_unexplored_corner_goal_picks_the_least_explored_quadrant():
    m = torch.ones(3, 20, 8, 8, dtype=torch.uint8)
    m[0, 1, :4, 4:] = 0  # env 0: quadrant (row lo, col hi) unexplored
    m[1, 1, 4:, 4:7] = 0  # env 1: (row hi, col hi) 3/4 unexplored, (row hi, col lo) 1/4
    m[1, 1, 4:, :1] = 0
    m[2, 1] = 0  # env 2: a four-way tie goes to the lowest index
    goal = UnexploredCornerGoal()(TensorDict({keys.LOCAL_MAP: m}, [3]))[keys.GOAL]
    expect = CandidateGoal(corner_candidates()).inv(
        TensorDict({keys.GOAL_INDEX: torch.tensor([1, 3, 0])}, [3]))[keys.GOAL]
    assert torch.equal(goal, expect)
    assert isinstance(goal_policy("corner_unexplored"), UnexploredCornerGoal)


def _two_frontiers():
    """A free corridor (rows 18-21) whose two ends open onto unknown space: a long
    frontier at the far left and a short one at the right, beside the agent."""
    gm = torch.zeros(1, 4, 80, 80, dtype=torch.uint8)
    gm[0, 1, 10:30, 2:60] = 1  # explored
    gm[0, 0, 10:30, 2:60] = 1  # ... all obstacle
    gm[0, 0, 12:28, 2:40] = 0  # wide free room on the left, opens at column 2
    gm[0, 0, 17:23, 40:60] = 0  # narrow corridor to the right, opens at column 59
    td = TensorDict({keys.GLOBAL_MAP: gm, keys.GLOBAL_MAP_ORIGIN: torch.zeros(1, 2),
                     keys.MAP_ORIGIN: torch.zeros(1, 2),
                     keys.POSE: torch.tensor([[5.0, 2.0, 0.0]])}, [1])
    return td


@pytest.mark.parametrize("selection,side", [("default", "left"), ("farthest", "left"),
                                            ("nearest", "right")])
def test_frontier_selection_rules(selection, side):
    td = _two_frontiers()
    assert frontier_map(td[keys.GLOBAL_MAP]).sum() > 0
    goal = FrontierGoal(selection, map_size=160, obstacle_dilation=0, band=(0.0, 100.0))(td)
    col = float(goal[keys.GOAL][0, 1]) * 160 * 0.05  # world x of the goal
    assert (col < 1.0) if side == "left" else (col > 5.0), col


def test_frontier_needs_known_selection():
    with pytest.raises(ValueError, match="selection"):
        FrontierGoal("closest")


def test_random_goal_depends_on_episode_and_step_only():
    td = TensorDict({keys.EPISODE_INDEX: torch.tensor([1, 2]),
                     keys.EPISODE_STEPS: torch.tensor([25, 25])}, [2])
    a = RandomGoal(seed=3)(td.clone())[keys.GOAL]
    b = RandomGoal(seed=3)(td[1:].clone())[keys.GOAL]
    assert torch.equal(a[1:], b) and not torch.equal(a[0], a[1])


def test_goal_policy_names():
    with pytest.raises(ValueError, match="policy"):
        goal_policy("greedy")
