"""measured_noise: hand-counted fates, and the noisy detector's own rates recovered."""

import math

import pytest
import torch

from torchnav.categories import BACKGROUND, OTHER, category_id
from torchnav.perception.noise_calibration import measured_noise
from torchnav.perception.noisy_detector import NoiseModel, NoisyDetector

CHAIR, COUCH, TV, BED = (category_id(n) for n in ("chair", "couch", "tv", "bed"))
TABLE = category_id("dining table")


def _frames(n):
    sem = torch.full((n, 100, 100), BACKGROUND)
    return sem, torch.zeros(n, 100, 100, dtype=torch.int32), sem.clone()


def _put(sem, inst, pred, f, box, true, seen, iid):
    r0, r1, c0, c1 = box
    sem[f, r0:r1, c0:c1], inst[f, r0:r1, c0:c1], pred[f, r0:r1, c0:c1] = true, iid, seen


def test_hand_counted_misses_confusions_false_positives_and_blobs():
    sem, inst, pred = _frames(4)
    big = (0, 10, 0, 10)  # 1 % of the image: not small
    for f, seen in enumerate([BACKGROUND, CHAIR, CHAIR, COUCH]):  # 4 large chairs
        _put(sem, inst, pred, f, big, CHAIR, seen, 1)
    for f in (0, 1):  # 2 small chairs (4 px: 0.0004 of the image), both missed
        _put(sem, inst, pred, f, (50, 52, 50, 52), CHAIR, BACKGROUND, 2)
    _put(sem, inst, pred, 0, (20, 30, 20, 30), OTHER, TV, 3)  # other furniture -> tv
    _put(sem, inst, pred, 1, (20, 30, 20, 30), OTHER, OTHER, 3)
    _put(sem, inst, pred, 2, (20, 30, 20, 30), TABLE, TABLE, 3)
    pred[3, 60:70, 60:65] = BED  # 50 background px called bed: over half a blob (39.3 px)
    pred[2, 60:62, 60:62] = BED  # 4 px: no blob
    m = measured_noise(pred, sem, inst)
    assert dict(m.category_miss_rate) == {"chair": 0.25, "dining table": 0.0}
    assert m.confusion == (("chair", "couch", round(1 / 3, 4)),)
    x = 1 - 0.0004 / 0.002  # the small chairs' size term; each misses 1 - 0.25 more
    assert m.miss_small == pytest.approx(round(0.75 * x / x ** 2, 4))
    assert m.false_positive_rate == round(1 / 3, 4)  # 1 of 3 non-goal instances
    assert m.blob_rate == 0.25 and m.miss_per_metre == 0.0
    assert math.pi * (m.blob_radius * 100) ** 2 / 2 < 50


def test_the_noisy_detectors_own_rates_are_recovered():
    sem, inst, _ = _frames(600)
    for iid, (true, box) in enumerate([(BED, (0, 20, 0, 20)), (CHAIR, (30, 50, 30, 50)),
                                       (OTHER, (60, 80, 60, 80))], start=1):
        r0, r1, c0, c1 = box
        sem[:, r0:r1, c0:c1], inst[:, r0:r1, c0:c1] = true, iid
    truth = NoiseModel(miss_rate=0.2, category_miss_rate=(("bed", 0.3),), miss_per_metre=0.0,
                       miss_small=0.0, confusion=(("bed", "couch", 0.15),),
                       false_positive_rate=0.1, blob_rate=0.0)
    pred = NoisyDetector(truth, seed=3)(sem, inst, torch.ones(600, 100, 100, 1))
    m = measured_noise(pred, sem, inst)
    rates = dict(m.category_miss_rate)
    assert rates["bed"] == pytest.approx(0.3, abs=0.06)
    assert rates["chair"] == pytest.approx(0.2, abs=0.06)
    (a, b, rate), = [row for row in m.confusion if row[0] == "bed"]
    assert (a, b) == ("bed", "couch") and rate == pytest.approx(0.15, abs=0.05)
    assert m.false_positive_rate == pytest.approx(0.1, abs=0.04)
    assert m.blob_rate == 0.0
