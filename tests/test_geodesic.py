"""Geodesic fields and success regions on known geometry and real houses."""

import numpy as np
import pytest

from torchnav.categories import category_id
from torchnav.sim.geodesic import GridGraph, distance_field, instance_mask, success_region
from torchnav.sim.house import scene_id


def _open(n=120):
    mask = np.ones((1, n, n), bool)
    return mask, np.zeros((1, n, n), np.float32)


def test_straight_lines_within_three_percent():
    mask, h = _open()
    src = np.zeros_like(mask)
    src[0, 10, 10] = True
    d = distance_field(GridGraph(mask, h), src)[0]
    for dy, dx in [(0, 100), (100, 0), (60, 80), (30, 95), (100, 100), (17, 53)]:
        true = 0.05 * np.hypot(dy, dx)
        got = d[10 + dy, 10 + dx]
        assert true - 1e-5 <= got <= true * 1.03, (dy, dx, got, true)


def test_wall_forces_a_detour():
    mask, h = _open(100)
    mask[0, 50, :90] = False  # a wall with a gap at the east end
    src = np.zeros_like(mask)
    src[0, 40, 10] = True
    d = distance_field(GridGraph(mask, h), src)[0]
    detour = 0.05 * (np.hypot(40 - 50, 90 - 10) + np.hypot(60 - 50, 90 - 10))
    assert d[60, 10] >= detour * 0.999
    assert d[60, 10] <= detour * 1.04  # stencil error plus one cell around the wall end
    mask[0, 50, :] = False  # no gap: unreachable
    assert np.isinf(distance_field(GridGraph(mask, h), src)[0][60, 10])


def test_climb_limit_cuts_edges():
    mask, h = _open(20)
    h[0, :, 10:] = 0.5  # a 0.5 m ledge
    src = np.zeros_like(mask)
    src[0, 5, 2] = True
    d = distance_field(GridGraph(mask, h, max_climb=0.2), src)[0]
    assert np.isfinite(d[:, :10]).all() and np.isinf(d[:, 10:]).all()


def test_success_region_semexp_rule(store):
    sid = scene_id(3, 1)
    data = store.scene(sid)
    toilet = category_id("toilet")
    region = success_region(data.house, data.grid, toilet, 0)
    assert region.any() and (region <= data.grid.navigable).all()
    feet = [instance_mask(data.grid, o.instance_id) for o in data.house.objects
            if o.semantic == toilet]
    jj, ii = np.nonzero(region[0])
    near = np.zeros(jj.shape, bool)
    for foot in feet:
        fj, fi = np.nonzero(foot)
        dist = np.hypot(jj[:, None] - fj[None], ii[:, None] - fi[None]).min(1) * 0.05
        near |= dist <= 1.0 + 1e-6
    assert near.all()  # never farther than 1 m (as the crow flies) from a toilet


def test_habitat_rule_is_view_point_based(store):
    sid = scene_id(3, 1)
    data = store.scene(sid)
    bed = category_id("bed")
    semexp = success_region(data.house, data.grid, bed, 0)
    habitat = success_region(data.house, data.grid, bed, 0, rule="habitat")
    assert habitat.any() and not np.array_equal(semexp, habitat)
    with pytest.raises(ValueError, match="success_rule"):
        success_region(data.house, data.grid, bed, 0, rule="gibson")


def test_field_spans_both_storeys(store):
    sid = scene_id(5, 2)
    field = store.goal_field(sid, goal=4, storey=1)  # toilet upstairs
    grid = store.scene(sid).grid
    assert np.isfinite(field[0][grid.navigable[0]]).mean() > 0.95
    assert np.isfinite(field[1][grid.navigable[1]]).mean() > 0.95
    assert field[0][grid.navigable[0]].min() > 2.0  # downstairs is far from the region
