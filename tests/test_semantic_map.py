"""SemanticMap: a wall at a known distance lands on the right cells; invalid depth and
partial resets behave; bad map sizes are refused."""

import math

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from torchnav import keys
from torchnav.categories import BACKGROUND, category_id
from torchnav.keys import LOCAL_MAP
from torchnav.perception.projection import camera_points
from torchnav.perception.semantic_map import EXPLORED, OBSTACLE, SemanticMap
from torchnav.sim.camera import Camera

CAM = Camera(40, 30)


def _frame(pose, depth=2.0, sem=BACKGROUND, b=None):
    b = b or pose.shape[0]
    return TensorDict({
        keys.DEPTH: torch.full((b, CAM.height, CAM.width, 1), depth),
        "semantic": torch.full((b, CAM.height, CAM.width), sem, dtype=torch.long),
        keys.POSE: pose,
    }, batch_size=[b])


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, math.pi, -math.pi / 2, 0.7])
def test_wall_lands_on_the_right_cells(yaw):
    pose = torch.tensor([[3.0, -1.0, yaw]])
    sm = SemanticMap(map_size=240, camera=CAM)
    local = sm._reset(None, _frame(pose))[LOCAL_MAP][0]
    obst = local[OBSTACLE].nonzero().numpy()
    assert len(obst) > 10
    # cell centres back to world coordinates: the wall plane is 2 m ahead along yaw
    g_origin = sm.origin[0].numpy() + sm.window[0].flip(0).numpy() * 0.05
    xy = g_origin + (obst[:, ::-1] + 0.5) * 0.05
    ahead = (xy - [3.0, -1.0]) @ np.array([math.cos(yaw), math.sin(yaw)])
    assert np.abs(ahead - 2.0).max() <= 0.05 * math.sqrt(2) + 1e-6
    # the lateral extent matches the field of view at 2 m
    side = (xy - [3.0, -1.0]) @ np.array([math.sin(yaw), -math.cos(yaw)])
    half = 2.0 * (CAM.width / 2 - 0.5) / CAM.focal
    assert abs(side.max() - half) < 0.1 and abs(side.min() + half) < 0.1
    assert local[EXPLORED].sum() >= local[OBSTACLE].sum()


def test_points_off_the_global_map_are_dropped_not_wrapped():
    # the agent stands 1 m inside the global map's west edge and looks west at a wall
    # 2 m away: every point falls off the map, none may land anywhere else
    sm = SemanticMap(map_size=240, camera=CAM)
    start = torch.tensor([[0.0, 0.0, 0.0]])
    sm._reset(None, _frame(start, depth=0.0))
    x_edge = float(sm.origin[0, 0])
    pose = torch.tensor([[x_edge + 1.0, 0.0, math.pi]])
    sm._call(_frame(pose))
    assert sm.glob[0, OBSTACLE].sum() == 0 and sm.pooled[0, OBSTACLE].sum() == 0
    assert sm.local[0, OBSTACLE].sum() == 0
    # facing east instead, the same wall is mapped 2 m ahead
    sm._call(_frame(torch.tensor([[x_edge + 1.0, 0.0, 0.0]])))
    cols = sm.glob[0, OBSTACLE].nonzero()[:, 1]
    assert len(cols) > 10 and bool(((cols - 60).abs() <= 1).all())


def test_invalid_depth_is_not_an_obstacle():
    pose = torch.tensor([[0.0, 0.0, 0.0]] * 4)
    depth = torch.tensor([0.0, float("nan"), float("inf"), CAM.max_depth])
    td = _frame(pose)
    td[keys.DEPTH] = depth.view(4, 1, 1, 1).expand(4, CAM.height, CAM.width, 1).clone()
    local = SemanticMap(camera=CAM)._reset(None, td)[LOCAL_MAP]
    assert local[:, OBSTACLE].sum() == 0 and local[:, EXPLORED].sum() == 0


def test_category_threshold_and_channel():
    pose = torch.tensor([[0.0, 0.0, 0.0]])
    local = SemanticMap(camera=CAM)._reset(None, _frame(pose, sem=category_id("bed")))[LOCAL_MAP]
    assert local[0, 4 + category_id("bed")].sum() > 0
    assert local[0, 4 + category_id("couch")].sum() == 0
    pts, valid = camera_points(_frame(pose)[keys.DEPTH], pose, CAM)
    assert valid.all() and torch.allclose(pts[..., 0], torch.full_like(pts[..., 0], 2.0))


def test_partial_reset_clears_only_masked_envs():
    pose = torch.tensor([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    sm = SemanticMap(camera=CAM)
    sm._reset(None, _frame(pose))
    before = sm.glob[1].clone()
    td = _frame(pose, depth=0.0)  # nothing seen in the fresh frame
    sm._reset(TensorDict({"_reset": torch.tensor([[True], [False]])}, [2]), td)
    assert sm.glob[0, OBSTACLE].sum() == 0
    assert torch.equal(sm.glob[1, OBSTACLE], before[OBSTACLE])


def test_bad_map_size():
    with pytest.raises(ValueError, match="map_size"):
        SemanticMap(map_size=241)
    with pytest.raises(ValueError, match="map_size"):
        SemanticMap(map_size=120)


def test_explored_area_counts_the_global_map_cells():
    # the running count equals a sum over the whole global map through walks, points
    # off the map, frames hitting cells already seen, and a partial reset
    gen = torch.Generator().manual_seed(0)
    sm = SemanticMap(camera=CAM)
    pose = torch.tensor([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.0, 2.0]])

    def frame(pose):
        td = _frame(pose)
        td[keys.DEPTH] = torch.rand(3, CAM.height, CAM.width, 1, generator=gen) * 6.0
        return td

    def summed():
        return sm.glob[:, EXPLORED].sum((1, 2)).float() * sm.res ** 2

    area = sm._reset(None, frame(pose))[keys.EXPLORED_AREA]
    assert torch.equal(area, summed()) and bool((area > 0).all())
    for step in range(12):
        pose = pose + torch.tensor([[0.9, 0.0, 0.5], [0.0, -1.3, 0.3], [0.05, 0.0, 0.0]])
        area = sm._call(frame(pose))[keys.EXPLORED_AREA]
        assert torch.equal(area, summed()), step
        if step == 5:
            reset = TensorDict({"_reset": torch.tensor([[False], [True], [False]])}, [3])
            area = sm._reset(reset, frame(pose))[keys.EXPLORED_AREA]
            assert torch.equal(area, summed())
    assert float(summed()[0]) > float(summed()[2])  # env 0 walked off its first view


def test_a_held_map_copy_is_never_overwritten():
    sm = SemanticMap(camera=CAM)
    pose = torch.tensor([[0.0, 0.0, 0.0]])
    first = sm._reset(None, _frame(pose))
    kept = first[LOCAL_MAP].clone()
    for _ in range(3):  # later frames see more, into copies of their own
        pose = pose + torch.tensor([[0.0, 0.0, 0.8]])
        later = sm._call(_frame(pose))
    assert torch.equal(first[LOCAL_MAP], kept)
    assert not torch.equal(later[LOCAL_MAP], kept)
    assert torch.equal(later[LOCAL_MAP], sm.local[:, :4 + 16])
