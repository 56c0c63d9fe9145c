"""Detect: gt is the identity, the noisy error model does what its rates say."""

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import Compose, TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchnav import keys
from torchnav.categories import BACKGROUND, category_id
from torchnav.perception.detect import Detect
from torchnav.perception.noisy_detector import NoiseModel, NoisyDetector
from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD

ZERO = NoiseModel(miss_rate=0.0, miss_per_metre=0.0, miss_small=0.0, confusion=(),
                  false_positive_rate=0.0, blob_rate=0.0)
CHAIR, COUCH, BED, TABLE = (category_id(n) for n in ("chair", "couch", "bed", "dining table"))


def _frames(b=8, h=24, w=32, cats=(CHAIR, BED, COUCH, TABLE), seed=0):
    """Frames of 4x4-pixel instances on a background, one category each in turn."""
    g = torch.Generator().manual_seed(seed)
    sem = torch.full((b, h, w), BACKGROUND)
    inst = torch.zeros(b, h, w, dtype=torch.long)
    k = 0
    for r in range(0, h, 6):
        for c in range(0, w, 6):
            k += 1
            sem[:, r:r + 4, c:c + 4] = cats[k % len(cats)]
            inst[:, r:r + 4, c:c + 4] = k
    depth = 0.5 + 4 * torch.rand(b, h, w, 1, generator=g)
    return TensorDict({keys.SEMANTIC_GT: sem, keys.INSTANCE_GT: inst, keys.DEPTH: depth,
                       keys.RGB: torch.zeros(b, h, w, 3, dtype=torch.uint8)}, [b])


def _run(det, td):
    return det._call(td.clone())[keys.SEMANTIC]


def test_gt_is_identity():
    td = _frames()
    assert torch.equal(_run(Detect("gt"), td), td[keys.SEMANTIC_GT])


def test_noisy_with_zero_rates_is_gt():
    td = _frames()
    assert torch.equal(_run(Detect("noisy", noise=ZERO), td), td[keys.SEMANTIC_GT])


def test_miss_rate_one_detects_nothing_but_other():
    td = _frames(cats=(CHAIR, BED, COUCH, 15))
    out = _run(Detect("noisy", noise=NoiseModel(miss_rate=1.0, confusion=(), blob_rate=0.0,
                                                false_positive_rate=0.0)), td)
    assert set(out.unique().tolist()) == {15, BACKGROUND}  # "other" is not a detector class


def test_rates_set_in_a_config_reach_the_detector():
    """detector=noisy with +detector.options.noise.* (the study's dose-response rows):
    the chain's detector runs the configured rates, here zero ones (the identity)."""
    from torchnav.chains import navigation_options
    from torchnav.recipe_config import compose_config
    cfg = compose_config("evaluate", ["detector=noisy", "+detector.options.noise.miss_rate=0",
                                      "+detector.options.noise.miss_per_metre=0",
                                      "+detector.options.noise.miss_small=0",
                                      "+detector.options.noise.confusion=[]",
                                      "+detector.options.noise.false_positive_rate=0",
                                      "+detector.options.noise.blob_rate=0"])
    options = navigation_options(cfg, "val_mini", 1, 25, 500)
    td = _frames()
    assert torch.equal(_run(Detect(options.detector, **options.detector_options), td),
                       td[keys.SEMANTIC_GT])
    with pytest.raises(ValueError, match="noise.miss is unknown"):
        Detect("noisy", noise={"miss": 0.5})


def test_confusion_relabels_bed_as_couch():
    td = _frames()
    noise = NoiseModel(**{**ZERO.__dict__, "confusion": (("bed", "couch", 1.0),)})
    out = _run(Detect("noisy", noise=noise), td)
    gt = td[keys.SEMANTIC_GT]
    assert (out[gt == BED] == COUCH).all() and not (out == BED).any()
    assert torch.equal(out[gt != BED], gt[gt != BED])


def test_false_positives_only_relabel_non_goal_instances_and_background():
    td = _frames()
    noise = NoiseModel(**{**ZERO.__dict__, "false_positive_rate": 1.0, "blob_rate": 1.0,
                          "blob_radius": 0.1})
    out = _run(Detect("noisy", noise=noise), td)
    gt = td[keys.SEMANTIC_GT]
    assert (out[gt == TABLE] < 6).all()  # every table became a goal category
    assert torch.equal(out[gt < 6], gt[gt < 6])
    assert ((gt == BACKGROUND) & (out < 6)).any()  # blobs on the background


def test_same_seed_same_output():
    td = _frames()
    a = _run(Detect("noisy", seed=3), td)
    assert torch.equal(a, _run(Detect("noisy", seed=3), td))
    assert not torch.equal(a, _run(Detect("noisy", seed=4), td))


@pytest.mark.parametrize("rate", [0.1, 0.3])
def test_measured_miss_rate_is_near_the_configured_one(rate):
    td = _frames(b=256)
    noise = NoiseModel(**{**ZERO.__dict__, "miss_rate": rate})
    out = _run(Detect("noisy", noise=noise, seed=5), td)
    inst, gt = td[keys.INSTANCE_GT], td[keys.SEMANTIC_GT]
    corner = (inst > 0) & (torch.roll(inst, 1, 1) != inst) & (torch.roll(inst, 1, 2) != inst)
    missed = (out[corner] == BACKGROUND) & (gt[corner] != BACKGROUND)
    assert corner.sum() > 3000
    assert abs(missed.float().mean().item() - rate) < 0.025


def test_miss_rate_grows_with_distance_and_small_size():
    td = _frames(b=128)
    near = td.clone()
    near[keys.DEPTH] = torch.full_like(near[keys.DEPTH], 1.0)
    far = td.clone()
    far[keys.DEPTH] = torch.full_like(far[keys.DEPTH], 4.0)
    noise = NoiseModel(**{**ZERO.__dict__, "miss_per_metre": 0.2, "small_fraction": 0.05,
                          "miss_small": 0.5})
    gt = td[keys.SEMANTIC_GT] != BACKGROUND
    miss = [(_run(Detect("noisy", noise=noise), t)[gt] == BACKGROUND).float().mean().item()
            for t in (near, far)]
    # 16-pixel instances are 2% of a 768-pixel frame: the size term alone adds 0.3
    assert abs(miss[0] - 0.3) < 0.05 and abs(miss[1] - 0.9) < 0.05


def test_bad_backend_and_rates():
    with pytest.raises(ValueError, match="backend='nope'.*allowed.*gt.*noisy"):
        Detect("nope")
    with pytest.raises(ValueError, match="miss_rate"):
        NoiseModel(miss_rate=1.5)
    with pytest.raises(ValueError, match="confusion.*'bed'"):
        NoiseModel(confusion=(("bed", "couch", 0.7), ("bed", "chair", 0.5)))
    with pytest.raises(ValueError, match="object_category"):
        NoiseModel(confusion=(("bde", "couch", 0.1),))
    with pytest.raises(ValueError, match="options"):
        Detect(NoisyDetector(), seed=1)


def test_specs_in_a_rendered_chain():
    env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2),
                         Compose(RenderRGBD(Camera(40, 30)), Detect("noisy")))
    check_env_specs(env)
    td = env.rollout(3)
    assert td["next", keys.SEMANTIC].shape[-2:] == (30, 40)
