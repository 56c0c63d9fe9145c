"""After an oracle episode in a rendered house the map matches the house: obstacle IoU
>= 0.8 on seen cells (one-cell tolerance, see torchnav.eval.map_quality) and every
goal-category cell within 0.25 m of a true instance (gt detector)."""

import numpy as np
import pytest
import torch
from torchrl.envs import Compose, TransformedEnv

from torchnav.eval.map_quality import category_distance, obstacle_iou, true_obstacles
from torchnav.nav.oracle import GeodesicOracle
from torchnav.perception.detect import Detect
from torchnav.perception.semantic_map import EXPLORED, OBSTACLE, SemanticMap
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.render_rgbd import RenderRGBD


@pytest.fixture(scope="module")
def mapped(store):
    src = EpisodeSource("val_mini", store)
    base = ObjectNavEnv("val_mini", num_envs=1, source=src)
    sm = SemanticMap()
    env = TransformedEnv(base, Compose(RenderRGBD(), Detect("gt"), sm))
    oracle = GeodesicOracle(base)
    td = env.reset()
    while not bool(td["done"].any()):
        td = env.step(oracle(td))["next"]
    ep = base.episodes[0]
    house = store.scene(ep.scene_id).house
    return house, ep.floor_id, sm.glob[0].numpy(), tuple(sm.origin[0].tolist())


def test_obstacles_match_the_house(mapped):
    house, storey, g, origin = mapped
    truth = true_obstacles(house, storey, origin, g.shape[1:], 0.05)
    seen = g[EXPLORED] > 0
    assert (g[OBSTACLE] > 0).sum() > 500
    assert obstacle_iou(g[OBSTACLE] > 0, truth, seen) >= 0.8


def test_goal_category_cells_lie_on_true_instances(mapped):
    house, storey, g, origin = mapped
    found = 0
    for c in range(6):
        cells = g[4 + c] > 0
        if cells.any():
            d = category_distance(house, storey, c, origin, g.shape[1:], 0.05)
            assert d[cells].max() <= 0.25, f"category {c}"
            found += int(cells.sum())
    assert found > 50


def test_iou_tolerance_is_symmetric_and_exact_without_offsets():
    t = np.zeros((10, 10), bool)
    t[3:6, 3:6] = True
    seen = np.ones_like(t)
    assert obstacle_iou(t, t, seen, 0) == 1.0
    shifted = np.roll(t, 1, 0)
    assert obstacle_iou(shifted, t, seen, 0) < 0.6 and obstacle_iou(shifted, t, seen) == 1.0
    assert obstacle_iou(torch.zeros(10, 10, dtype=torch.bool).numpy(), t, seen) == 0.0
