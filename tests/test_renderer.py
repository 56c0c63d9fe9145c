"""Renderer: exactness against the per-pixel reference tracer, known geometry, depth rules."""

import numpy as np
import pytest
import torch

from torchnav.categories import BACKGROUND
from torchnav.sim.camera import Camera
from torchnav.sim.house import generate_house
from torchnav.sim.occupancy import nav_grid
from torchnav.sim.reference_tracer import trace_reference
from torchnav.sim.renderer import Rays, RenderSettings, band_prims, prim_table, render
from torchnav.sim.scene import PrimitiveList
from torchnav.sim.scene_batch import SceneBatch

CAM = Camera(40, 30)


def _batch(house_or_prims, holes=(), storeys=((0.0, 2.6),)):
    class _H:  # the minimal house interface SceneBatch.write reads
        primitives = house_or_prims

    h = house_or_prims if hasattr(house_or_prims, "primitives") else _H()
    if not hasattr(house_or_prims, "primitives"):
        h.holes, h.storeys = holes, storeys
    return SceneBatch.empty(1, 64, torch.device("cpu")).write(torch.tensor([0]), [h])


def _random_poses(house, rng, n):
    g = nav_grid(house)
    out = []
    for _ in range(n):
        s = int(rng.integers(house.num_storeys))
        jj, ii = np.nonzero(g.navigable[s])
        k = int(rng.integers(jj.size))
        fz = float(g.height[s, jj[k], ii[k]])
        x = g.origin[0] + (ii[k] + 0.5) * g.resolution
        y = g.origin[1] + (jj[k] + 0.5) * g.resolution
        storey = int(house.num_storeys > 1 and fz > 1.5)
        out.append((x, y, float(rng.uniform(-np.pi, np.pi)), fz, storey))
    return out


@pytest.mark.parametrize("seed,storeys", [(3, 1), (11, 1), (1, 2), (6, 2)])
def test_matches_reference_tracer(seed, storeys):
    house = generate_house(seed, storeys)
    sb = _batch(house)
    rng = np.random.default_rng(seed)
    poses = _random_poses(house, rng, 5)
    if storeys == 2:  # one pose on the stairs, looking up the stairwell
        x0, y0, x1, y1 = house.holes[0]
        poses.append(((x0 + x1) / 2, (y0 + y1) / 2, 0.0, 1.5, 0))
    f = CAM.focal
    cos_col = f / np.hypot(f, np.arange(CAM.width) + 0.5 - CAM.width / 2)
    ambiguous = 0
    for x, y, yaw, fz, storey in poses:
        out = render(sb, torch.tensor([[x, y, yaw]]), torch.tensor([fz + 0.88]),
                     torch.tensor([storey]), CAM)
        ref = trace_reference(house.primitives, (x, y, yaw), fz + 0.88, CAM)
        assert np.isfinite(ref["depth"]).all()
        depth = out["hit_distance"][0].numpy() * cos_col[None]
        assert np.abs(depth - ref["depth"]).max() < 1e-3
        clear = ~ref["ambiguous"]
        assert (out["semantic_gt"][0].numpy() == ref["semantic"])[clear].all()
        assert (out["instance_gt"][0].numpy() == ref["instance"])[clear].all()
        ambiguous += int(ref["ambiguous"].sum())
    assert ambiguous <= 0.001 * len(poses) * CAM.width * CAM.height


def _wall(x=3.0):
    p = PrimitiveList()
    p.box((x + 0.05, 0.0), (0.05, 50.0), (-1.0, 4.0), (0.5, 0.5, 0.5))
    return p.build()


@pytest.mark.parametrize("yaw", [0.0, np.pi / 2, np.pi, -np.pi / 2])
def test_wall_at_known_distance(yaw):
    """A plane's z-depth is the same at every pixel: the wall distance."""
    p = PrimitiveList()
    c, s = np.cos(yaw), np.sin(yaw)
    # a wall 3 m ahead of the camera, facing it, whatever the yaw
    half = (0.05, 50.0) if abs(c) > 0.5 else (50.0, 0.05)
    p.box((3.05 * c, 3.05 * s), half, (-1.0, 4.0), (0.5, 0.5, 0.5))
    out = render(_batch(p.build()), torch.tensor([[0.0, 0.0, yaw]]), torch.tensor([0.88]),
                 torch.tensor([0]), CAM)
    assert torch.allclose(out["depth"], torch.full_like(out["depth"], 3.0), atol=1e-4)
    assert (out["semantic_gt"] == BACKGROUND).all()


def test_top_face_of_a_box_below_the_camera():
    p = PrimitiveList()
    p.box((1.0, 0.0), (0.8, 1.0), (0.0, 0.4), (0.5, 0.5, 0.5), semantic=6, instance=3)
    out = render(_batch(p.build()), torch.tensor([[0.0, 0.0, 0.0]]), torch.tensor([0.88]),
                 torch.tensor([0]), CAM)
    # the bottom-centre pixel looks down at slope s: it hits the top at (0.88 - 0.4) / |s|
    f = CAM.focal
    s = (CAM.height / 2 - (CAM.height - 0.5)) / np.hypot(f, 0.5)
    t = (0.88 - 0.4) / abs(s)
    assert 0.2 < t < 1.8  # inside the footprint, so the top face is what it sees
    col = CAM.width // 2
    assert out["semantic_gt"][0, -1, col] == 6 and out["instance_gt"][0, -1, col] == 3
    assert out["hit_distance"][0, -1, col].item() == pytest.approx(t, abs=1e-4)


def test_depth_out_of_range_conventions():
    pose, z, st = torch.tensor([[0.0, 0.0, 0.0]]), torch.tensor([0.88]), torch.tensor([0])
    far = render(_batch(_wall(7.0)), pose, z, st, CAM)
    assert torch.all(far["depth"] == 5.0)  # Habitat clips to max_depth
    near = render(_batch(_wall(0.3)), pose, z, st, CAM)
    assert torch.all(near["depth"] == 0.5)
    zero = render(_batch(_wall(7.0)), pose, z, st, CAM, RenderSettings(depth_out_of_range="zero"))
    assert torch.all(zero["depth"] == 0.0)
    with pytest.raises(ValueError, match="depth_out_of_range"):
        RenderSettings(depth_out_of_range="nan")


def test_large_resolution_and_batch_shapes():
    house = generate_house(3)
    sb = SceneBatch.empty(2, 64, torch.device("cpu")).write(torch.tensor([0, 1]), [house] * 2)
    (x, y, yaw, fz, st), = _random_poses(house, np.random.default_rng(0), 1)
    pose = torch.tensor([[x, y, yaw], [x, y, yaw + 1.0]])
    out = render(sb, pose, torch.tensor([0.88, 0.88]), torch.tensor([0, 0]), Camera(640, 480))
    assert out["rgb"].shape == (2, 480, 640, 3) and out["rgb"].dtype == torch.uint8
    assert out["depth"].shape == (2, 480, 640, 1)
    small = render(sb, pose, torch.tensor([0.88, 0.88]), torch.tensor([0, 0]), Camera(160, 120))
    # the same view at 4x resolution: the label histogram agrees within 2%
    big = torch.bincount(out["semantic_gt"][0].flatten(), minlength=17).float() / 480 / 640
    sm = torch.bincount(small["semantic_gt"][0].flatten(), minlength=17).float() / 160 / 120
    assert (big - sm).abs().max() < 0.02


def test_camera_validation():
    with pytest.raises(ValueError, match="width"):
        Camera(161, 120)
    with pytest.raises(ValueError, match="hfov"):
        Camera(hfov_deg=190)


def test_render_transform_noise(store):
    from torchrl.envs import TransformedEnv

    from torchnav.sim.env import ObjectNavEnv
    from torchnav.sim.render_rgbd import RenderRGBD

    def frames(**kw):
        env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2, store=store), RenderRGBD(**kw))
        return env.reset()

    clean, noisy = frames(), frames(depth_noise_std=0.05, rgb_noise_std=8.0)
    rel = (noisy["depth"] / clean["depth"] - 1.0)
    inside = (clean["depth"] > 0.6) & (clean["depth"] < 4.5)
    assert 0.03 < rel[inside].std().item() < 0.07
    assert noisy["depth"].min() >= 0.5 and noisy["depth"].max() <= 5.0
    diff = noisy["rgb"].float() - clean["rgb"].float()
    assert 5.0 < diff.std().item() < 9.0
    assert torch.equal(noisy["semantic_gt"], clean["semantic_gt"])
    with pytest.raises(ValueError, match="noise"):
        RenderRGBD(depth_noise_std=-1.0)


def test_more_candidates_than_visible_prisms():
    house = generate_house(3)
    sb = _batch(house)
    out = render(sb, torch.tensor([[-50.0, -50.0, 3.5]]), torch.tensor([0.88]),
                 torch.tensor([0]), CAM, RenderSettings(candidates=33))
    assert (out["semantic_gt"] == BACKGROUND).all()  # outside, looking away: nothing


@pytest.mark.parametrize("candidates,band_prisms", [(1, 48), (2, 48), (8, 1)])
def test_overflow_columns_match_reference_tracer(candidates, band_prisms):
    """With 1 or 2 first-pass candidates most columns go through the overflow re-render;
    with 1 prism per band (16, the smallest table) so do the crowded bands' columns."""
    house = generate_house(11)
    sb = _batch(house)
    f = CAM.focal
    cos_col = f / np.hypot(f, np.arange(CAM.width) + 0.5 - CAM.width / 2)
    settings = RenderSettings(candidates=candidates, band_prisms=band_prisms)
    crowded = 0
    for x, y, yaw, fz, storey in _random_poses(house, np.random.default_rng(7), 3):
        pose = torch.tensor([[x, y, yaw]])
        culled = band_prims(sb, prim_table(sb), pose, Rays(CAM, pose.device),
                            settings.band_columns, band_prisms)
        crowded += int((culled.seen > culled.prims.shape[2]).sum())
        out = render(sb, pose, torch.tensor([fz + 0.88]), torch.tensor([storey]), CAM,
                     settings)
        ref = trace_reference(house.primitives, (x, y, yaw), fz + 0.88, CAM)
        depth = out["hit_distance"][0].numpy() * cos_col[None]
        assert np.abs(depth - ref["depth"]).max() < 1e-3
        clear = ~ref["ambiguous"]
        assert (out["semantic_gt"][0].numpy() == ref["semantic"])[clear].all()
        assert (out["instance_gt"][0].numpy() == ref["instance"])[clear].all()
    if band_prisms == 1:
        assert crowded > 0  # the crowded bands' path was exercised


def test_scene_batch_refuses_labels_the_renderer_cannot_pack():
    """Texture, semantic and instance share one float32 in the renderer's prism table."""
    from dataclasses import replace

    from torchnav.sim.scene_batch import LABEL_LIMITS
    house = generate_house(3)
    p = house.primitives
    big = p.instance.copy()
    big[0] = LABEL_LIMITS["instance"]

    class _H:
        primitives, holes, storeys = replace(p, instance=big), house.holes, house.storeys

    with pytest.raises(ValueError, match=r"primitives\.instance must be in 0\.\.65535"):
        SceneBatch.empty(1, 64, torch.device("cpu")).write(torch.tensor([0]), [_H()])
    offset = LABEL_LIMITS["instance"] - 1 - int(p.instance.max())  # the largest ids
    _H.primitives = replace(p, instance=p.instance + offset)
    x, y, yaw, fz, storey = _random_poses(house, np.random.default_rng(0), 1)[0]
    pose = (torch.tensor([[x, y, yaw]]), torch.tensor([0.88]), torch.tensor([0]), CAM)
    base = render(_batch(house), *pose)
    out = render(SceneBatch.empty(1, 64, torch.device("cpu")).write(torch.tensor([0]),
                                                                     [_H()]), *pose)
    hit = torch.isfinite(base["hit_distance"])
    assert hit.all() and torch.equal(out["semantic_gt"], base["semantic_gt"])
    assert torch.equal(out["instance_gt"], torch.where(hit, base["instance_gt"] + offset, 0))


@pytest.mark.parametrize("candidates,band_prisms", [(8, 32), (1, 48), (8, 1)])
def test_colourless_render_equals_the_colour_render_but_for_rgb(candidates, band_prisms):
    """Without colour only the label is carried through compositing; depth, labels and
    hit distances stay identical bit for bit, in the first pass, the overflow re-render
    (1 candidate) and the crowded bands (1 prism per band), on both storeys."""
    house = generate_house(6, 2)
    sb = SceneBatch.empty(4, 64, torch.device("cpu")).write(torch.arange(4), [house] * 4)
    poses = _random_poses(house, np.random.default_rng(3), 4)
    pose = torch.tensor([p[:3] for p in poses])
    cam_z = torch.tensor([p[3] + 0.88 for p in poses])
    storey = torch.tensor([p[4] for p in poses])
    settings = RenderSettings(candidates=candidates, band_prisms=band_prisms)
    full = render(sb, pose, cam_z, storey, CAM, settings)
    bare = render(sb, pose, cam_z, storey, CAM, settings, rgb=False)
    assert sorted(bare) == sorted(k for k in full if k != "rgb")
    for key, value in bare.items():
        assert torch.equal(value, full[key]), key
    assert (full["semantic_gt"] != BACKGROUND).any()
