"""Map augmentation: each piece on a constructed frame or map, on and off."""

import torch
from tensordict import TensorDict

from torchnav import keys
from torchnav.categories import BACKGROUND
from torchnav.perception.map_augment import MapAugment, close_holes, remove_small_blobs
from torchnav.perception.semantic_map import EXPLORED, OBSTACLE, SemanticMap
from torchnav.sim.camera import Camera

CAM = Camera(160, 120)
OFF = MapAugment.off()


def _frame(depth):
    return TensorDict({keys.DEPTH: depth[None, ..., None],
                       keys.SEMANTIC: torch.full((1, CAM.height, CAM.width), BACKGROUND),
                       keys.POSE: torch.zeros(1, 3)}, [1])


def _floor(drop=0.0, max_d=None):
    """Depth of a level floor ``drop`` m below the agent's (0 above the horizon)."""
    dv = CAM.row_offsets()[:, None].expand(CAM.height, CAM.width)
    d = (CAM.mount_height + drop) * CAM.focal / (-dv).clamp_min(1e-6)
    d = torch.where(dv < 0, d, torch.zeros_like(d))
    return torch.where(d <= (max_d or CAM.max_depth), d, torch.zeros_like(d))


def _wall(top_only=False):
    """A wall 2 m ahead; with ``top_only`` only its part 0.9-1.38 m high is seen."""
    d = torch.full((CAM.height, CAM.width), 2.0)
    if top_only:
        h = CAM.mount_height + 2.0 * CAM.row_offsets() / CAM.focal
        d[~((h > 0.9) & (h < 1.38))] = 0.0
    return d


def _obstacles(sm, td):
    return int(sm._reset(None, td)[keys.LOCAL_MAP][0, OBSTACLE].sum())


def test_tall_obstacle_band():
    td = _frame(_wall(top_only=True))
    assert _obstacles(SemanticMap(camera=CAM, augment=OFF), td.clone()) == 0
    tall = MapAugment(**{**OFF.__dict__, "tall_obstacles": True})
    assert _obstacles(SemanticMap(camera=CAM, augment=tall), td.clone()) > 20


def test_fresh_free_space_clears_stale_obstacles():
    def run(aug):
        sm = SemanticMap(camera=CAM, augment=aug)
        before = _obstacles(sm, _frame(_wall()))
        after = int(sm._call(_frame(_floor()))[keys.LOCAL_MAP][0, OBSTACLE].sum())
        return before, after, int(sm.pooled[0, OBSTACLE].sum())

    before, after, pooled = run(OFF)
    assert before > 20 and after == before
    before, after, pooled = run(MapAugment(**{**OFF.__dict__, "clear_free": True,
                                              "free_points": 1}))
    assert after < 0.2 * before and pooled < 0.2 * before  # the pooled copy follows


def test_stair_map_near_the_agent():
    aug = MapAugment(**{**OFF.__dict__, "stairs": True, "stair_radius": 3.0})
    sm = SemanticMap(camera=CAM, augment=aug)
    level = sm._reset(None, _frame(_floor()))[keys.STAIR_MAP][0]
    assert level.sum() == 0
    down = sm._call(_frame(_floor(drop=0.4)))[keys.STAIR_MAP][0]
    cells = down.nonzero().float()
    agent = sm.here[0] - sm.window[0]
    dist = (cells + 0.5 - agent.float()).norm(dim=1) * 0.05
    assert len(cells) > 50 and dist.max() <= 3.0 + 0.08  # only near the agent
    again = sm._call(_frame(_floor()))[keys.STAIR_MAP][0]
    assert again.sum() < 0.35 * down.sum()  # seen level again: cleared where points land
    assert keys.STAIR_MAP not in SemanticMap(camera=CAM)._reset(None, _frame(_floor()))


def test_remove_small_blobs():
    m = torch.zeros(1, 20, 20, dtype=torch.bool)
    m[0, 2, 2] = True  # 1 cell
    m[0, 5, 5:7] = m[0, 6, 6] = True  # 3 cells, diagonal link
    m[0, 10, 2:12] = True  # a wall line, 10 cells
    m[0, 0, 15:17] = True  # 2 cells touching the border: size unknown, kept
    m[0, 14:16, 14:17] = True  # 6 cells
    out = remove_small_blobs(m, 6)
    assert not out[0, 2, 2] and not out[0, 5:7, 5:7].any()
    assert out[0, 10, 2:12].all() and out[0, 0, 15:17].all() and out[0, 14:16, 14:17].all()
    assert torch.equal(remove_small_blobs(m, 1), m)


def test_fill_holes_closes_small_gaps_only():
    m = torch.zeros(1, 20, 20, dtype=torch.bool)
    m[0, 2:18, 2:18] = True
    m[0, 5, 5] = False  # a one-cell hole
    m[0, 9:16, 9:16] = False  # a large unexplored room
    out = close_holes(m, 3)
    assert out[0, 5, 5] and not out[0, 10:15, 10:15].any()
    assert torch.equal(out & m, m)


def test_filters_act_on_the_written_map_not_the_state():
    aug = MapAugment(**{**OFF.__dict__, "remove_blobs": True, "fill_holes": True})
    sm = SemanticMap(camera=CAM, augment=aug)
    d = torch.zeros(CAM.height, CAM.width)
    d[60:64, 80] = 2.0  # a lone obstacle speck and its explored cell
    d[80:, :] = _floor()[80:, :]
    local = sm._reset(None, _frame(d))[keys.LOCAL_MAP][0]
    assert local[OBSTACLE].sum() == 0 and sm.local[0, OBSTACLE].sum() > 0
    assert local[EXPLORED].sum() >= sm.local[0, EXPLORED].sum()
