"""Map augmentation: each piece on a constructed frame or map, on and off."""

import pytest
import torch
import torch.nn.functional as F
from tensordict import TensorDict

from torchnav import keys
from torchnav.categories import BACKGROUND
from torchnav.chains import NavigationOptions, goal_policy, navigation_env
from torchnav.perception import map_augment, semantic_map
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


def _blobs_reference(mask, min_cells):
    """The full-window max_pool2d label propagation the cropped one must match."""
    b, h, w = mask.shape
    x = mask[:, None].float()
    lab = torch.arange(1, h * w + 1, dtype=torch.float32).view(1, 1, h, w) * x
    for _ in range(min_cells - 2):
        lab = F.max_pool2d(lab, 3, 1, 1) * x
    hi = F.max_pool2d(lab, 3, 1, 1)
    lo = -F.max_pool2d(-torch.where(x > 0, lab, float(h * w + 1)), 3, 1, 1)
    border = torch.ones(h, w, dtype=torch.bool)
    border[1:-1, 1:-1] = False
    unstable = (x > 0) & ((hi != lab) | (lo != lab) | border)
    idx = lab.long().view(b, -1)
    size = torch.zeros(b, h * w + 1).scatter_add_(1, idx, x.view(b, -1))
    bad = torch.zeros(b, h * w + 1).scatter_reduce_(1, idx, unstable.view(b, -1).float(), "amax")
    small = (size < min_cells) & (bad == 0)
    return mask & ~small.gather(1, idx).view(b, h, w)


def _close_reference(mask, kernel):
    grown = F.max_pool2d(mask[:, None].float(), kernel, 1, kernel // 2)
    return (-F.max_pool2d(-grown, kernel, 1, kernel // 2))[:, 0] > 0


def _random_masks(seed, count=40):
    """Batches of random masks: sparse specks to dense walls, envs with boxes of very
    different sizes and places (on every border, in a corner, empty), odd shapes."""
    g = torch.Generator().manual_seed(seed)

    def rand(*shape):
        return torch.rand(*shape, generator=g)

    def randint(lo, hi):
        return int(torch.randint(lo, hi, (), generator=g))

    for _ in range(count):
        b, h, w = randint(1, 6), randint(1, 40), randint(1, 40)
        m = rand(b, h, w) < rand(b, 1, 1) * 0.7
        for e in range(b):
            kind = randint(0, 4)
            if kind == 0:
                m[e] = False
            elif kind == 1:  # a box anywhere, touching a border or not
                r, c = randint(0, h), randint(0, w)
                keep = torch.zeros(h, w, dtype=torch.bool)
                keep[r:r + randint(1, 12), c:c + randint(1, 12)] = True
                m[e] &= keep
        yield m


def _bordered():
    """Specks on each border, in each corner and one cell inside, per env."""
    m = torch.zeros(8, 12, 12, dtype=torch.bool)
    for e, (r, c) in enumerate([(0, 5), (11, 5), (5, 0), (5, 11), (0, 0), (11, 11),
                                (1, 5), (5, 10)]):
        m[e, r, c] = True
        m[e, r + 1 if r < 11 else r - 1, c] = True
    return m


def test_remove_small_blobs_keeps_components_on_the_window_border():
    out = remove_small_blobs(_bordered(), 6)
    assert out[:6].sum((1, 2)).tolist() == [2] * 6  # on the border: kept
    assert out[6:].sum() == 0  # one cell in: a 2-cell blob, removed


@pytest.mark.parametrize("seed", [0, 1])
def test_remove_small_blobs_equals_the_full_window_reference(seed):
    masks = [*_random_masks(seed), _bordered(), torch.ones(3, 9, 7, dtype=torch.bool),
             torch.zeros(2, 5, 5, dtype=torch.bool)]
    for m in masks:
        for k in range(1, 9):
            assert torch.equal(remove_small_blobs(m, k), _blobs_reference(m, k)), (m.shape, k)


def test_remove_small_blobs_with_more_labels_than_int16_holds():
    g = torch.Generator().manual_seed(3)
    m = torch.rand(2, 200, 190, generator=g) < 0.93  # > 32767 set cells in an env
    m[0, 50:53, 50:53] = False
    m[0, 51, 51] = True  # one enclosed speck
    assert m[0].sum() >= 2 ** 15
    out = remove_small_blobs(m, 6)
    assert not out[0, 51, 51] and torch.equal(out, _blobs_reference(m, 6))


@pytest.mark.parametrize("seed", [0, 1])
def test_close_holes_equals_the_full_window_reference(seed):
    masks = [*_random_masks(seed + 10), _bordered(), torch.ones(3, 9, 7, dtype=torch.bool),
             torch.zeros(2, 5, 5, dtype=torch.bool)]
    for m in masks:
        for k in (1, 3, 5):
            assert torch.equal(close_holes(m, k), _close_reference(m, k)), (m.shape, k)


def test_whole_window_paths_equal_the_reference(monkeypatch):
    """Off the CPU the filters run on the whole window (no host read)."""
    monkeypatch.setattr(map_augment, "_box_of", lambda m, margin: map_augment._whole_window(m))
    for m in [*_random_masks(4, 20), _bordered()]:
        for k in range(1, 8):
            assert torch.equal(map_augment._without_small_blobs_dense(m, k),
                               _blobs_reference(m, k))
        for k in (3, 5):
            assert torch.equal(close_holes(m, k), _close_reference(m, k))


def _local_maps(monkeypatch, blobs, close):
    """Every written local_map of 2 macro steps of the augmented chain on val_mini."""
    monkeypatch.setattr(semantic_map, "remove_small_blobs", blobs)
    monkeypatch.setattr(semantic_map, "close_holes", close)
    written, raw, write = [], [], SemanticMap._write

    def record(self, td):
        out = write(self, td)
        written.append(out[keys.LOCAL_MAP].clone())
        raw.append(self.local[:, :EXPLORED + 1].clone())
        return out

    monkeypatch.setattr(SemanticMap, "_write", record)
    env = navigation_env(NavigationOptions("val_mini", num_envs=2, macro_steps=8,
                                           augment=True))
    policy, td = goal_policy("frontier"), env.reset()
    for _ in range(2):
        td = env.step(policy(td))["next"]
    return torch.stack(written), torch.stack(raw)


def test_augmented_episode_writes_the_reference_local_maps(monkeypatch):
    new, raw = _local_maps(monkeypatch, remove_small_blobs, close_holes)
    ref, _ = _local_maps(monkeypatch, _blobs_reference, _close_reference)
    assert len(new) == 17 and new[:, :, OBSTACLE].sum() > 0  # reset + 2 x 8 steps
    # both filters act: specks dropped, holes filled
    assert new[:, :, OBSTACLE].sum() < raw[:, :, OBSTACLE].sum()
    assert new[:, :, EXPLORED].sum() > raw[:, :, EXPLORED].sum()
    assert torch.equal(new, ref)
