"""Procedural houses: layout rules, furnishing by room, determinism, bad input."""

from collections import Counter

import numpy as np
import pytest

from torchnav.categories import CATEGORIES, NUM_CATEGORIES, category_id
from torchnav.sim.episodes import load_split
from torchnav.sim.house import generate_house, house_from_scene_id, parse_scene_id, scene_id
from torchnav.sim.layout import shared_edge
from torchnav.sim.occupancy import nav_grid

SEEDS = range(12)


@pytest.fixture(scope="module")
def houses():
    return [generate_house(s) for s in SEEDS] + [generate_house(s, 2) for s in range(4)]


def test_rooms_area_and_doorways(houses):
    for h in houses:
        for s in range(h.num_storeys):
            rooms = [r for r in h.rooms if r.storey == s]
            assert 3 <= len(rooms) <= 9, [r.kind for r in rooms]
        area = nav_grid(h).navigable_area()
        assert 40.0 <= area <= 200.0, (h.scene_id, area)
        assert all(d.width >= 0.8 - 1e-9 for d in h.doors), h.scene_id
        kinds = {r.kind for r in h.rooms}
        assert "hallway" in kinds and "bathroom" in kinds


def test_narrow_corridors_and_closets(houses):
    widths = []
    for h in houses:
        for r in h.rooms:
            x0, y0, x1, y1 = r.rect
            if r.kind in ("hallway", "closet"):
                widths.append(min(x1 - x0, y1 - y0))
    assert all(0.9 - 1e-9 <= w <= 1.2 + 1e-9 for w in widths), widths
    assert sum(r.kind == "closet" for h in houses for r in h.rooms) >= 5


def test_every_room_reachable_through_openings(houses):
    for h in houses:
        for s in range(h.num_storeys):
            ids = [i for i, r in enumerate(h.rooms) if r.storey == s]
            links = {i: set() for i in ids}
            for d in h.doors:
                if d.storey == s:
                    a, b = d.rooms
                    assert shared_edge(h.rooms[a], h.rooms[b]) is not None
                    links[a].add(b)
                    links[b].add(a)
            seen, todo = {ids[0]}, [ids[0]]
            while todo:
                for j in links[todo.pop()] - seen:
                    seen.add(j)
                    todo.append(j)
            assert seen == set(ids), h.scene_id


def test_objects_by_room_type_and_parts(houses):
    where = Counter()
    seen = set()
    for h in houses:
        parts = Counter(int(i) for i in h.primitives.instance if i > 0)
        for o in h.objects:
            seen.add(o.semantic)
            where[(CATEGORIES[o.semantic] if o.semantic < NUM_CATEGORIES else "other",
                   h.rooms[o.room].kind)] += 1
            if o.semantic < NUM_CATEGORIES:
                assert parts[o.instance_id] >= 2, (CATEGORIES[o.semantic], h.scene_id)
    assert set(range(NUM_CATEGORIES)) <= seen
    beds = {k: v for k, v in where.items() if k[0] == "bed"}
    toilets = {k: v for k, v in where.items() if k[0] == "toilet"}
    assert beds and all(room == "bedroom" for _, room in beds)
    assert toilets and all(room == "bathroom" for _, room in toilets)
    assert all(room in ("living room", "bedroom") for c, room in where if c == "couch")
    assert all(room == "kitchen" for c, room in where if c in ("oven", "refrigerator"))


def test_objects_stay_out_of_walls(houses):
    """Every object's box lies inside its room's interior (walls are WALL thick on each
    side of a room's rectangle): potted plants' foliage, bed lengths and cabinet tops
    once reached up to 10 cm into a wall."""
    from torchnav.sim.house import WALL
    for h in houses + [generate_house(s) for s in range(100_000, 100_012)]:
        for o in h.objects:
            x0, y0, x1, y1 = h.rooms[o.room].rect
            bx0, by0, bx1, by1 = o.bbox[:4]
            into_wall = max(x0 + WALL - bx0, y0 + WALL - by0, bx1 - x1 + WALL, by1 - y1 + WALL)
            assert into_wall <= 1e-9, (h.scene_id, o.instance_id, o.semantic, into_wall)


def test_look_alikes_share_colours(houses):
    def colours(cat):
        p = [h.primitives for h in houses]
        return np.concatenate([x.color[x.semantic == category_id(cat)] for x in p])

    bed, couch = colours("bed"), colours("couch")
    # some couch part is within a small colour distance of some bed part
    d = np.linalg.norm(bed[:, None] - couch[None], axis=-1).min()
    assert d < 0.08


def test_two_storey_stairs_connect_floors():
    h = generate_house(5, 2)
    g = nav_grid(h)
    assert h.num_storeys == 2 and len(h.holes) == 1
    steps = [z1 for w, z1 in zip(h.primitives.walkable, h.primitives.z[:, 1], strict=True)
             if w and 0.0 < z1 < 3.0 + 1e-9]
    assert np.allclose(np.diff(sorted(set(np.round(steps, 6)))), 3.0 / 16)
    shared = g.navigable[0] & g.navigable[1] & np.isclose(g.height[0], g.height[1])
    assert shared.sum() > 50  # stair cells belong to both storeys


def test_regenerates_bit_identically():
    a, b = generate_house(42), generate_house(42)
    assert a.primitives.fingerprint() == b.primitives.fingerprint()
    assert a.primitives.fingerprint() != generate_house(43).primitives.fingerprint()


@pytest.mark.parametrize("split", ["val", "multifloor_val"])
def test_split_scenes_match_frozen_fingerprints(split):
    scenes = load_split(split).scenes
    for sid, fp in scenes.items():
        assert house_from_scene_id(sid).primitives.fingerprint() == fp, sid


def test_train_scene_sample_matches_fingerprints():
    scenes = load_split("train").scenes
    assert len(scenes) >= 200
    for sid in sorted(scenes)[::25]:
        assert house_from_scene_id(sid).primitives.fingerprint() == scenes[sid], sid


def test_bad_input_names_the_field():
    with pytest.raises(ValueError, match="storeys"):
        generate_house(1, 3)
    with pytest.raises(ValueError, match="seed"):
        generate_house(-1)
    with pytest.raises(ValueError, match="scene_id"):
        parse_scene_id("gibson/Allensville")
    with pytest.raises(ValueError, match="generator version 1"):
        parse_scene_id("tn1-s000003-f1-A")  # houses of an older generator are refused
    with pytest.raises(ValueError, match="appearance"):
        generate_house(1, 1, "Z")
    assert parse_scene_id(scene_id(12, 2, "B")) == (12, 2, "B")


def test_navigable_cells_keep_the_agent_radius_from_every_solid():
    """Reference: the exact distance from each navigable cell's centre to every box and
    cylinder in the body band (a flat single-storey house) is at least the radius, and
    the grid is not more cautious than one cell (5 cm) beyond it."""
    from torchnav.sim.occupancy import AgentBody
    from torchnav.sim.scene import CYLINDER
    body = AgentBody()
    for seed in (3, 7, 100_001):
        h = generate_house(seed)
        g, p = nav_grid(h, body), h.primitives
        jj, ii = np.nonzero(g.navigable[0])
        x = g.origin[0] + (ii + 0.5) * g.resolution
        y = g.origin[1] + (jj + 0.5) * g.resolution
        floor = h.storeys[0][0]
        near = np.full(x.shape, np.inf)
        for k in range(p.num):
            z0, z1 = p.z[k]
            if p.walkable[k] or not (z0 < floor + body.height and z1 > floor + body.max_climb):
                continue
            dx, dy = np.abs(x - p.center[k, 0]), np.abs(y - p.center[k, 1])
            if p.kind[k] == CYLINDER:
                d = np.hypot(dx, dy) - p.half[k, 0]
            else:
                d = np.hypot(np.maximum(dx - p.half[k, 0], 0), np.maximum(dy - p.half[k, 1], 0))
            near = np.minimum(near, d)
        assert near.min() >= body.radius - 1e-9, (h.scene_id, near.min())
        assert near.min() < body.radius + g.resolution, (h.scene_id, near.min())
