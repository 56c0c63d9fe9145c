"""``measured_noise``: the :class:`NoiseModel` whose error rates are a detector's measured
ones, so the noisy detector's levels sit where real detectors live.

A detector's label maps are compared with the ground truth of the same frames, one
ground-truth instance at a time, in the noise model's own terms:

* an instance is *detected* when at least ``hit_fraction`` of its pixels carry one of
  the 15 category labels; its detected label is the most frequent of them;
* *miss*: per category, the share of its instances of at least ``small_fraction`` of
  the image that go undetected (``category_miss_rate``); the extra misses of smaller
  instances give ``miss_small`` (least squares on the model's linear size term). The
  frames carry no depth, so size stands in for distance: ``miss_per_metre`` is 0;
* *confusion*: per category, the shares of its detected instances labelled as another
  category (a goal instance as any category, a non-goal one as another non-goal one),
  rows of at least ``min_rate``;
* *false positive*: the share of instances outside the six goal categories (other
  furniture included) that are detected as a goal category;
* *blobs*: the share of frames whose background pixels (walls, floor) hold at least
  half a blob's area of goal-category labels.

>>> import torch
>>> from torchnav.categories import BACKGROUND, category_id
>>> sem = torch.full((2, 10, 10), BACKGROUND); inst = torch.zeros(2, 10, 10, dtype=torch.int32)
>>> sem[:, :5, :5], inst[:, :5, :5] = category_id("bed"), 1
>>> pred = sem.clone(); pred[1, :5, :5] = category_id("couch")  # frame 1 calls it a couch
>>> m = measured_noise(pred, sem, inst)
>>> m.category_miss_rate, m.confusion
((('bed', 0.0),), (('bed', 'couch', 0.5),))
"""

from __future__ import annotations

import math

import torch

from torchnav.categories import BACKGROUND, CATEGORIES, GOAL_CATEGORIES, NUM_CATEGORIES
from torchnav.perception.noisy_detector import NUM_IDS, NoiseModel


def instance_votes(pred: torch.Tensor, semantic_gt: torch.Tensor,
                   instance_gt: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Return, per ground-truth instance of the (B, H, W) frames, its true label, its
    image share and its (17,) predicted-label pixel counts."""
    b, h, w = semantic_gt.shape
    frame = torch.arange(b, device=pred.device)[:, None, None].long()
    key = ((frame << 32) | instance_gt.long())[instance_gt > 0]
    uid, inv = torch.unique(key, return_inverse=True)
    n = uid.shape[0]
    votes = torch.bincount(inv * NUM_IDS + pred[instance_gt > 0].long(),
                           minlength=n * NUM_IDS).view(n, NUM_IDS)
    truth = torch.zeros(n, dtype=torch.long, device=pred.device).scatter_reduce_(
        0, inv, semantic_gt[instance_gt > 0].long(), "amax", include_self=False)
    return truth, votes.sum(1).double() / (h * w), votes


def measured_noise(pred: torch.Tensor, semantic_gt: torch.Tensor, instance_gt: torch.Tensor,
                   hit_fraction: float = 0.5, min_rate: float = 0.01,
                   base: NoiseModel = NoiseModel()) -> NoiseModel:
    """Return ``base`` with the error rates measured on (B, H, W) predicted and true label
    maps (see the module doc); categories without an instance keep ``base.miss_rate``."""
    truth, area, votes = instance_votes(pred, semantic_gt, instance_gt)
    in_cat = votes[:, :NUM_CATEGORIES]
    detected = in_cat.sum(1) >= hit_fraction * votes.sum(1)
    label = in_cat.argmax(1)
    small = area < base.small_fraction
    goal = len(GOAL_CATEGORIES)
    miss_rates, confusion, excess, size = [], [], [], []
    for c in range(NUM_CATEGORIES):
        mine = truth == c
        large = mine & ~small
        if not bool(mine.any()):
            continue
        p = float((~detected[large]).double().mean()) if bool(large.any()) else base.miss_rate
        miss_rates.append((CATEGORIES[c], round(p, 4)))
        x = (1 - area[mine & small] / base.small_fraction).tolist()
        excess += [float(not d) - p for d in detected[mine & small].tolist()]
        size += x
        seen = mine & detected
        allowed = range(NUM_CATEGORIES) if c < goal else range(goal, NUM_CATEGORIES)
        for d in allowed:
            rate = float((label[seen] == d).double().mean()) if bool(seen.any()) else 0.0
            if d != c and rate >= min_rate:
                confusion.append((CATEGORIES[c], CATEGORIES[d], round(rate, 4)))
    fit = sum(e * x for e, x in zip(excess, size, strict=True))
    miss_small = fit / max(sum(x * x for x in size), 1e-12)
    non_goal = (truth >= goal) & (truth < BACKGROUND)
    fp = (detected & (label < goal))[non_goal].double().mean() if bool(non_goal.any()) else 0.0
    w = semantic_gt.shape[-1]
    blob_area = math.pi * (base.blob_radius * w) ** 2 / 2
    fake = ((semantic_gt == BACKGROUND) & (pred < goal)).flatten(1).sum(1)
    return NoiseModel(
        miss_rate=base.miss_rate, category_miss_rate=tuple(miss_rates), miss_per_metre=0.0,
        near_distance=base.near_distance, small_fraction=base.small_fraction,
        miss_small=round(min(max(miss_small, 0.0), 1.0), 4), confusion=tuple(confusion),
        false_positive_rate=round(float(fp), 4),
        blob_rate=round(float((fake >= blob_area).double().mean()), 4),
        blob_radius=base.blob_radius)
