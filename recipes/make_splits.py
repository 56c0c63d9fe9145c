"""Generate torchnav's frozen benchmark splits (Habitat ObjectNav json.gz).

    python recipes/make_splits.py            # writes torchnav/data/splits/*/*.json.gz

Splits: ``train`` (240 houses, episodes drawn on the fly), ``val`` (5 houses x 200
episodes, the development split), ``val_mini`` (every 20th val episode: 50),
``multifloor_val`` (12 two-storey houses, 240 episodes) and the held-out ``test`` (20
single-storey houses x 50 episodes and 5 two-storey houses x 40: 1200 episodes, seeds
300000+ and 400000+, never used in development). Starts are at least 1.5 m (geodesic)
from the success region under every success rule. Every scene is stored with its
fingerprint, so a test can prove the houses regenerate bit-identically.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np
from tqdm import tqdm

from torchnav.categories import CATEGORIES, GOAL_CATEGORIES
from torchnav.sim.episode_source import sample_episode
from torchnav.sim.episodes import split_path, write_split
from torchnav.sim.geodesic import SUCCESS_RULES
from torchnav.sim.house import scene_id
from torchnav.sim.scene_store import SceneStore

TRAIN_SEEDS = [(s, 1) for s in range(1, 201)] + [(s, 2) for s in range(201, 241)]
VAL_SEED0 = 100_000
MULTIFLOOR_SEED0 = 200_000
TEST_SEED0 = 300_000  # single-storey test houses: the first 20 full houses from here
TEST_MULTIFLOOR_SEED0 = 400_000  # two-storey test houses: the first 5 from here
EPISODE_SEED, TEST_EPISODE_SEED = 20261213, 20261221


def _full_houses(store: SceneStore, seed0: int, storeys: int, count: int) -> list[str]:
    """Scenes (from ``seed0`` on) whose every storey with goals holds all six goals."""
    out, seed = [], seed0
    goals = set(GOAL_CATEGORIES)
    while len(out) < count:
        sid = scene_id(seed, storeys)
        house = store.scene(sid).house
        cats = set().union(*(house.categories_on_storey(s) for s in range(storeys)))
        if goals <= cats and (storeys == 1 or all(
                len(goals & house.categories_on_storey(s)) >= 3 for s in range(storeys))):
            out.append(sid)
        seed += 1
    return out


def _episodes(store, scenes, per_scene, rng, prefix):
    eps = []
    for sid in tqdm(scenes, desc=prefix):
        starts = set()
        while len([e for e in eps if e.scene_id == sid]) < per_scene:
            ep = sample_episode(store, sid, rng, f"{prefix}-{len(eps):04d}",
                                rules=SUCCESS_RULES)
            if ep is not None and ep.start_position not in starts:
                starts.add(ep.start_position)
                eps.append(ep)
    return eps


def _fingerprints(store, scenes):
    return {sid: store.scene(sid).house.primitives.fingerprint() for sid in scenes}


def main(out_root: Path | None = None) -> None:
    store = SceneStore(max_scenes=16)
    rng = np.random.default_rng(EPISODE_SEED)
    train = [scene_id(s, f) for s, f in TRAIN_SEEDS]
    fp = {}
    for sid in tqdm(train, desc="train houses"):
        fp[sid] = store.scene(sid).house.primitives.fingerprint()
    splits = {"train": ([], fp)}
    val_scenes = _full_houses(store, VAL_SEED0, 1, 5)
    val = _episodes(store, val_scenes, 200, rng, "val")
    splits["val"] = (val, _fingerprints(store, val_scenes))
    mini = val[::20]
    splits["val_mini"] = (mini, _fingerprints(store, sorted({e.scene_id for e in mini})))
    mf_scenes = _full_houses(store, MULTIFLOOR_SEED0, 2, 12)
    mf = _episodes(store, mf_scenes, 20, rng, "multifloor_val")
    splits["multifloor_val"] = (mf, _fingerprints(store, mf_scenes))
    test_rng = np.random.default_rng(TEST_EPISODE_SEED)
    single = _full_houses(store, TEST_SEED0, 1, 20)
    double = _full_houses(store, TEST_MULTIFLOOR_SEED0, 2, 5)
    test = (_episodes(store, single, 50, test_rng, "test")
            + _episodes(store, double, 40, test_rng, "test-mf"))
    splits["test"] = (test, _fingerprints(store, single + double))
    for name, (eps, scenes) in splits.items():
        path = split_path(name) if out_root is None else out_root / name / f"{name}.json.gz"
        write_split(path, name, eps, scenes)
        mix = Counter(e.object_category for e in eps)
        total = max(1, len(eps))
        print(f"{name}: {len(eps)} episodes, {len(scenes)} scenes; mix " + ", ".join(
            f"{CATEGORIES[c]} {mix[CATEGORIES[c]] / total:.2f}" for c in GOAL_CATEGORIES))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="root folder (default: package)")
    main(ap.parse_args().out)
