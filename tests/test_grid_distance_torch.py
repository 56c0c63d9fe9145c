"""The torch distance field (the planner's accelerator path) against the numba search,
on grids of known geometry: an open room, a wall with a gap, an unreachable region.

Tolerance: the torch solver adds the same path costs in float32 (the numba one in
float64), so finite values agree within 1e-4 m at 5 cm cells; which cells are
unreachable (inf) must agree exactly."""

import math

import pytest
import torch

from torchnav.nav.grid_distance import distance_fields, relaxed_distance_fields

RES = 0.05
ATOL = 1e-4  # metres


def _both(trav, goal, limit=None):
    ref = distance_fields(trav, goal, RES, limit, solver="numba")
    new = distance_fields(trav, goal, RES, limit, solver="torch")
    return ref, new


def _agree(ref, new):
    assert torch.equal(ref.isinf(), new.isinf())
    ok = ref.isfinite()
    torch.testing.assert_close(new[ok], ref[ok], atol=ATOL, rtol=0)


def _rooms(m=60):
    """Grid 0: an open room; 1: a wall with a gap; 2: a sealed box (unreachable inside)."""
    trav = torch.ones(3, m, m, dtype=torch.bool)
    trav[1, :, m // 2] = False
    trav[1, 5:8, m // 2] = True  # the gap, rows 5..7
    trav[2, 20:40, 20] = trav[2, 20:40, 39] = False
    trav[2, 20, 20:40] = trav[2, 39, 20:40] = False
    goal = torch.zeros(3, m, m, dtype=torch.bool)
    goal[0, 30, 30] = goal[1, 50, 55] = goal[2, 2, 2] = True
    return trav, goal


def test_open_room_is_the_octile_distance():
    trav, goal = _rooms()
    ref, new = _both(trav, goal)
    _agree(ref, new)
    dr, dc = 50 - 30, 10 - 30  # octile distance from the goal (30, 30) to (50, 10)
    octile = (max(abs(dr), abs(dc)) - min(abs(dr), abs(dc))) + math.sqrt(2) * min(abs(dr),
                                                                                 abs(dc))
    assert new[0, 50, 10].item() == pytest.approx(octile * RES, abs=ATOL)


def test_wall_with_a_gap_goes_through_the_gap():
    trav, goal = _rooms()
    ref, new = _both(trav, goal)
    _agree(ref, new)
    # (50, 5) is left of the wall, the goal (50, 55) right of it: the path bends at the
    # gap, so it is longer than the straight 50 cells
    assert new[1, 50, 5].item() > 50 * RES + 1.0
    assert new[1, 50, 5].isfinite()


def test_a_sealed_box_is_unreachable():
    trav, goal = _rooms()
    ref, new = _both(trav, goal)
    _agree(ref, new)
    assert new[2, 25:35, 25:35].isinf().all() and new[2, 10, 10].isfinite()


def test_random_grids_and_limits_agree():
    gen = torch.Generator().manual_seed(3)
    trav = torch.rand(4, 48, 48, generator=gen) > 0.3
    goal = torch.zeros(4, 48, 48, dtype=torch.bool)
    goal[0, 3, 4] = goal[1, 20, 25] = goal[1, 40, 2] = True  # grid 3: no goal at all
    goal[2, 10:14, 30:33] = True
    _agree(*_both(trav, goal))
    limit = torch.tensor([0.6, 1.0, math.inf, 0.3])
    ref, new = _both(trav, goal, limit)
    full = distance_fields(trav, goal, RES, solver="numba")
    away = (full - limit[:, None, None]).abs() > 1e-3  # off the limit's rounding edge
    assert torch.equal(ref.isinf() & away, new.isinf() & away)
    ok = ref.isfinite() & new.isfinite()
    torch.testing.assert_close(new[ok], ref[ok], atol=ATOL, rtol=0)
    assert new[3].isinf().all()


def test_bounded_sweeps_stop_early():
    free = torch.ones(1, 20, 20, dtype=torch.bool)
    goal = torch.zeros_like(free)
    goal[0, 0, 0] = True
    part = relaxed_distance_fields(free, goal, torch.tensor([math.inf]), max_sweeps=5)
    assert part[0, 5, 0] == 5 and part[0, 6, 0].isinf()  # five sweeps reach five cells


def test_unknown_solver_is_named():
    grid = torch.ones(1, 4, 4, dtype=torch.bool)
    with pytest.raises(ValueError, match="solver='cuda'; allowed"):
        distance_fields(grid, grid, solver="cuda")
