"""Episode files: Habitat format round trip, frozen splits, validation."""

import gzip
import json
import math
from collections import Counter

import numpy as np
import pytest

from torchnav.sim.episodes import (
    Episode,
    habitat_rotation,
    load_split,
    read_split,
    split_path,
    write_split,
    yaw_from_habitat,
)


@pytest.mark.parametrize("yaw", [0.0, 1.0, -2.5, math.pi / 2, math.pi])
def test_rotation_round_trip(yaw):
    back = yaw_from_habitat(habitat_rotation(yaw))
    assert math.isclose(math.cos(back), math.cos(yaw), abs_tol=1e-9)
    assert math.isclose(math.sin(back), math.sin(yaw), abs_tol=1e-9)


def test_habitat_frame():
    ep = Episode("1", "tn2-s000003-f1-A", (1.0, 2.0, 3.0), 0.0, "bed", 1, 4.0)
    d = ep.to_habitat()
    assert d["start_position"] == [1.0, 3.0, -2.0]  # y-up, -z is our +y
    # Habitat's agent faces -z; torchnav yaw 0 faces +x: a -90 degree turn about +y
    assert d["start_rotation"] == pytest.approx([0, -math.sqrt(0.5), 0, math.sqrt(0.5)])
    assert set(d) >= {"episode_id", "scene_id", "start_position", "start_rotation",
                      "object_category", "floor_id", "info"}
    assert d["info"]["geodesic_distance"] == 4.0


def test_frozen_split_shapes():
    val = load_split("val")
    per_scene = Counter(e.scene_id for e in val.episodes)
    assert len(val.episodes) == 1000 and len(per_scene) == 5
    assert set(per_scene.values()) == {200}
    assert 40 <= len(load_split("val_mini").episodes) <= 60
    mf = load_split("multifloor_val")
    assert len(mf.episodes) >= 200 and len(mf.scenes) >= 10
    assert all("-f2-" in sid for sid in mf.scenes)
    assert {e.floor_id for e in mf.episodes} == {0, 1}
    assert len(load_split("train").scenes) >= 200
    assert len({e.episode_id for e in val.episodes}) == 1000


def test_test_split_is_held_out_and_large():
    """The held-out split: >= 20 houses and >= 1000 episodes with a two-storey part, none
    of its houses (by id, seed or geometry) in any other split."""
    from torchnav.sim.house import parse_scene_id
    test = load_split("test")
    assert len(test.scenes) >= 20 and len(test.episodes) >= 1000
    assert any("-f2-" in sid for sid in test.scenes)
    assert {e.floor_id for e in test.episodes} == {0, 1}
    assert {e.scene_id for e in test.episodes} == set(test.scenes)
    others = [load_split(s) for s in ("train", "val", "val_mini", "multifloor_val")]
    for other in others:
        assert not set(test.scenes) & set(other.scenes), other.name
        assert not {parse_scene_id(s)[0] for s in test.scenes} & {
            parse_scene_id(s)[0] for s in other.scenes}, other.name
        assert not set(test.scenes.values()) & set(other.scenes.values()), other.name
    assert all(min(parse_scene_id(s)[0] for s in test.scenes) > parse_scene_id(s)[0]
               for o in others for s in o.scenes)


@pytest.mark.parametrize("split", ["val_mini", "test"])
def test_starts_are_clear_of_every_rules_region(split, store):
    """Every frozen start is >= 1.5 m from the success region under each rule, so any
    rule runs on the shipped splits (a sample of 40 episodes)."""
    from torchnav.sim.geodesic import SUCCESS_RULES
    episodes = load_split(split).episodes
    for ep in episodes[:: max(1, len(episodes) // 40)]:
        row, col = store.scene(ep.scene_id).grid.cell_of(*ep.start_position[:2])
        for rule in SUCCESS_RULES:
            field = store.goal_field(ep.scene_id, ep.goal, ep.floor_id, rule)
            assert field[ep.floor_id, row, col] >= 1.5, (ep.episode_id, rule)


def test_val_mini_episodes_agree_with_geometry(store):
    for ep in load_split("val_mini").episodes:
        field = store.goal_field(ep.scene_id, ep.goal, ep.floor_id)
        grid = store.scene(ep.scene_id).grid
        row, col = grid.cell_of(ep.start_position[0], ep.start_position[1])
        assert grid.navigable[ep.floor_id, row, col]
        assert field[ep.floor_id, row, col] == pytest.approx(ep.geodesic_distance, abs=1e-4)
        assert ep.geodesic_distance >= 1.5
        house = store.scene(ep.scene_id).house
        assert ep.start_position[2] == house.storeys[ep.floor_id][0]


def test_write_read_round_trip(tmp_path):
    eps = list(load_split("val_mini").episodes[:3])
    path = tmp_path / "x.json.gz"
    write_split(path, "x", eps, {"a": "b"})
    back = read_split(path)
    assert back.episodes[0].scene_id == eps[0].scene_id
    assert np.allclose(back.episodes[1].start_position, eps[1].start_position)
    assert math.isclose(back.episodes[2].start_yaw, eps[2].start_yaw, abs_tol=1e-9)


def _write(path, doc):
    with gzip.open(path, "wb") as f:
        f.write(json.dumps(doc).encode())


def test_malformed_files_name_the_field(tmp_path):
    good = load_split("val_mini").episodes[0].to_habitat()
    cases = {
        "object_category": dict(good, object_category="sofa"),
        "start_position": dict(good, start_position=[0.0, float("nan"), 1.0]),
        "start_position=.1e.308, 0.0, 1.0. must be 3 numbers within .-10000 m": dict(
            good, start_position=[1e308, 0.0, 1.0]),
        "start_rotation": dict(good, start_rotation=[0.0, 1.0]),
        "geodesic_distance": dict(good, info={}),
        "floor_id": dict(good, floor_id=-1),
        "'scene_id'": {k: v for k, v in good.items() if k != "scene_id"},
    }
    for field, ep in cases.items():
        p = tmp_path / "bad.json.gz"
        _write(p, {"episodes": [ep]})
        with pytest.raises(ValueError, match=field):
            read_split(p)
    p = tmp_path / "junk.json.gz"
    p.write_bytes(b"not gzip")
    with pytest.raises(ValueError, match="json.gz"):
        read_split(p)
    with pytest.raises(ValueError, match="split"):
        split_path("tset")


def test_nan_pose_is_rejected():
    with pytest.raises(ValueError, match="NaN"):
        Episode("1", "tn2-s000003-f1-A", (float("nan"), 0.0, 0.0), 0.0, "bed", 0, 1.0)


def test_episode_problem_names_what_makes_an_episode_unsolvable(store):
    import dataclasses

    from torchnav.categories import CATEGORIES, GOAL_CATEGORIES
    from torchnav.sim.episode_source import episode_problem, sample_episode

    for seed in range(1, 60):  # a train house lacking some goal category
        sid = f"tn2-s{seed:06d}-f1-A"
        present = store.scene(sid).house.categories_on_storey(0)
        missing = [CATEGORIES[c] for c in GOAL_CATEGORIES if c not in present]
        if missing:
            break
    ep = sample_episode(store, sid, np.random.default_rng(0), "e0")
    assert episode_problem(store, ep) is None
    absent = dataclasses.replace(ep, object_category=missing[0])
    assert episode_problem(store, absent) == (f"object_category={missing[0]!r} has no "
                                              f"instance on floor_id=0 of {sid}")
    assert "has 1 storeys" in episode_problem(store, dataclasses.replace(ep, floor_id=1))
    x, y, z = ep.start_position
    assert "not on navigable floor" in episode_problem(
        store, dataclasses.replace(ep, start_position=(x, y, z + 1.0)))
    grid = store.scene(sid).grid
    field = store.goal_field(sid, ep.goal, 0)[0]
    jj, ii = np.nonzero((field == 0) & grid.navigable[0])  # a start inside the region
    inside = (grid.origin[0] + (ii[0] + 0.5) * grid.resolution,
              grid.origin[1] + (jj[0] + 0.5) * grid.resolution, z)
    assert "inside the success region" in episode_problem(
        store, dataclasses.replace(ep, start_position=inside))
