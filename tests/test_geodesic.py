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


def _walled_room():
    """A 6 x 4 m room split at x = 3 m by a 10 cm wall with a door at y > 3.2 m, and a
    0.4 m box chair (instance 1) just east of the wall at (3.4, 1.0)."""
    from torchnav.sim.scene import House, ObjectInstance, PrimitiveList
    b = PrimitiveList()
    b.box((3.0, 2.0), (3.0, 2.0), (-0.1, 0.0), (0.5, 0.5, 0.5), walkable=True, storeys=1)
    b.box((3.0, 1.6), (0.05, 1.6), (0.0, 2.5), (0.9, 0.9, 0.9))  # wall, y in [0, 3.2]
    chair = category_id("chair")
    b.box((3.4, 1.0), (0.2, 0.2), (0.0, 0.9), (0.2, 0.2, 0.8), semantic=chair, instance=1)
    obj = ObjectInstance(1, chair, 0, 0, (3.2, 0.8, 3.6, 1.2, 0.0, 0.9))
    return House("tn2-s999999-f1-A", 999_999, b.build(), ((0.0, 2.5),), (), (obj,), (), (),
                 (0.0, 0.0, 6.0, 4.0)), chair


@pytest.mark.parametrize("rule, behind_wall, beside", [
    ("geodesic", False, True), ("semexp_circle", True, True), ("habitat", False, True)])
def test_each_success_rule_with_a_wall_between_agent_and_object(rule, behind_wall, beside):
    """0.6 m west of the chair but behind the wall: only SemExp's plain circle counts a
    stop there (the way around the wall is 3 m); 0.6 m north of it, all three do."""
    from torchnav.sim.occupancy import nav_grid
    house, chair = _walled_room()
    grid = nav_grid(house)
    region = success_region(house, grid, chair, 0, rule=rule)[0]
    cell = {k: grid.cell_of(x, y) for k, (x, y) in
            {"behind": (2.62, 1.02), "beside": (3.42, 1.82), "far": (5.52, 3.52)}.items()}
    assert all(grid.navigable[0][c] for c in cell.values())
    assert region[cell["behind"]] == behind_wall
    assert region[cell["beside"]] == beside
    assert not region[cell["far"]]  # 2.7 m away under every rule


def test_success_region_geodesic_rule(store):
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
    couch = category_id("couch")
    geodesic = success_region(data.house, data.grid, couch, 0)
    habitat = success_region(data.house, data.grid, couch, 0, rule="habitat")
    assert habitat.any() and not np.array_equal(geodesic, habitat)
    with pytest.raises(ValueError, match="success_rule"):
        success_region(data.house, data.grid, couch, 0, rule="gibson")


def test_field_spans_both_storeys(store):
    sid = scene_id(4, 2)
    field = store.goal_field(sid, goal=4, storey=1)  # toilet upstairs
    grid = store.scene(sid).grid
    assert np.isfinite(field[0][grid.navigable[0]]).mean() > 0.95
    assert np.isfinite(field[1][grid.navigable[1]]).mean() > 0.95
    assert field[0][grid.navigable[0]].min() > 2.0  # downstairs is far from the region
