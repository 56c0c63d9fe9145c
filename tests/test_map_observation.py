"""MapObservation: standard/height stacks, the compressed RGB round trip, orientation
bins, specs of the whole perception chain."""

import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import Compose, TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchnav import keys
from torchnav.categories import BACKGROUND
from torchnav.perception.detect import Detect
from torchnav.perception.map_observation import MapObservation, orientation_bin
from torchnav.perception.map_rgb import FIRST_CATEGORY, decode_map_rgb, encode_map_rgb
from torchnav.perception.semantic_map import SemanticMap
from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD

CAM = Camera(40, 30)


def _random_map(b=2, m=32, seed=0):
    g = torch.Generator().manual_seed(seed)
    local = (torch.rand(b, 20, m, m, generator=g) < 0.1).to(torch.uint8)
    local[:, 1] |= local[:, 0] | local[:, 4:].amax(1)  # obstacles and objects are explored
    return local


def test_compressed_round_trip_recovers_every_category():
    local = _random_map()
    code = decode_map_rgb(encode_map_rgb(local))
    cats = local[:, 4:] > 0
    mapped = cats.any(1)
    assert mapped.sum() > 100 and (code >= 0).all()
    assert torch.equal(code[mapped], FIRST_CATEGORY + cats.byte().argmax(1)[mapped])
    single = cats.sum(1) == 1  # a lone category comes back as itself
    assert torch.equal((code - FIRST_CATEGORY)[single], cats.byte().argmax(1)[single])
    rest = ~mapped
    expect = torch.where(local[:, 2] > 0, 4, torch.where(local[:, 3] > 0, 3, torch.where(
        local[:, 0] > 0, 2, torch.where(local[:, 1] > 0, 1, 0))))
    assert torch.equal(code[rest], expect[rest])


def _td(local, yaw=0.0):
    b, _, m, _ = local.shape
    return TensorDict({keys.LOCAL_MAP: local, keys.GLOBAL_MAP: local[:, :4].clone(),
                       keys.POSE: torch.tensor([[0.0, 0.0, yaw]] * b),
                       keys.HEIGHT_MAP: torch.rand(b, 2, m, m)}, [b])


def test_standard_stack_and_element_count():
    local = _random_map()
    std = MapObservation("standard")._call(_td(local))[keys.MAP_STD]
    rgb = MapObservation("compressed")._call(_td(local))[keys.MAP_RGB]
    assert std.shape == (2, 24, 32, 32) and std.dtype == torch.float32
    assert torch.equal(std[:, :4], local[:, :4].float()) and torch.equal(std[:, 8:],
                                                                          local[:, 4:].float())
    assert std.numel() >= 6 * rgb.numel() and rgb.dtype == torch.uint8


def test_height_mode_replaces_both_obstacle_channels():
    td = _td(_random_map())
    std = MapObservation("height", max_height=0.5)._call(td)[keys.MAP_STD]
    hm = (td[keys.HEIGHT_MAP] / 0.5).clamp(0, 1)
    assert torch.equal(std[:, 0], hm[:, 0]) and torch.equal(std[:, 4], hm[:, 1])


@pytest.mark.parametrize("deg,expect", [(0, 0), (4.9, 0), (5.1, 1), (-2.5, 71), (359, 71),
                                        (180, 36), (720 + 12, 2)])
def test_orientation_bins(deg, expect):
    assert int(orientation_bin(torch.tensor(math.radians(deg)))) == expect


def test_semantic_map_height_channel():
    depth = torch.full((1, CAM.height, CAM.width, 1), 2.0)
    td = TensorDict({keys.DEPTH: depth, keys.SEMANTIC: torch.full((1, 30, 40), BACKGROUND),
                     keys.POSE: torch.zeros(1, 3)}, [1])
    out = SemanticMap(camera=CAM, height_map=True)._reset(None, td)
    hm = out[keys.HEIGHT_MAP][0]
    wall = out[keys.LOCAL_MAP][0, 0] > 0
    assert abs(float(hm[0].max()) - 0.88) < 0.09  # the wall up to the band top (rows 8 cm apart)
    assert (hm[0][wall] >= 0.25).all() and float(hm[1].max()) == float(hm[0].max())


def test_bad_mode_and_missing_height():
    with pytest.raises(ValueError, match="mode='rgb'.*allowed.*standard"):
        MapObservation("rgb")
    with pytest.raises(ValueError, match="height_map=True"):
        env = TransformedEnv(ObjectNavEnv("val_mini"), Compose(
            RenderRGBD(CAM), Detect(), SemanticMap(camera=CAM), MapObservation("height")))
        assert env.observation_spec is None


@pytest.mark.parametrize("mode", ["standard", "compressed", "height"])
def test_chain_specs(mode):
    env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2), Compose(
        RenderRGBD(CAM), Detect("noisy"),
        SemanticMap(camera=CAM, augment=mode == "standard", height_map=mode == "height"),
        MapObservation(mode)))
    check_env_specs(env)


def test_codes_are_those_of_layer_by_layer_masked_fills():
    """Reference: fill each layer's code where its channel is marked, lowest priority
    first (the module doc's order), on a dense random map where layers overlap."""
    from torchnav.perception.map_rgb import PALETTE, map_codes

    g = torch.Generator().manual_seed(3)
    rate = torch.tensor([0.3] * 4 + [0.02] * 16)[:, None, None]  # every code wins somewhere
    local = (torch.rand(3, 20, 24, 24, generator=g) < rate).to(torch.uint8)
    expect = torch.zeros(3, 24, 24, dtype=torch.long)
    for ch, code in [(1, 1), (0, 2), (3, 3), (2, 4)] + [(4 + c, FIRST_CATEGORY + c)
                                                        for c in reversed(range(16))]:
        expect[local[:, ch] > 0] = code
    assert len(expect.unique()) == 21
    assert torch.equal(map_codes(local), expect)
    assert torch.equal(map_codes(local.bool()), expect)
    assert torch.equal(encode_map_rgb(local), PALETTE[expect].permute(0, 3, 1, 2))


@pytest.mark.parametrize("bad, match", [(torch.float32, "uint8 or bool"), (2, "values up to 2")])
def test_map_codes_name_a_map_that_is_not_0_1(bad, match):
    local = _random_map()
    local = local.to(bad) if isinstance(bad, torch.dtype) else local * bad
    with pytest.raises(ValueError, match=f"local_map must be .*{match}"):
        encode_map_rgb(local)
