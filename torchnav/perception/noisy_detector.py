"""``NoisyDetector``: ground truth through a seeded, per-instance error model.

Each object instance visible in a frame (``instance_gt`` > 0) gets one fate per frame,
drawn from one seeded generator, in this order:

1. *miss* (pixels become ``BACKGROUND``) with probability ``miss_rate`` (or its
   per-category override) ``+ miss_per_metre * max(0, mean depth - near_distance)
   + miss_small * max(0, 1 - area / small_fraction)``, clipped to [0, 1]; ``area`` is
   the instance's share of the image's pixels, so the model does not depend on the
   resolution. Only the 15 categories are missed ("other" furniture is not a detector
   class and keeps its label).
2. *confusion*: a detected instance of category ``a`` is labelled ``b`` with the rate
   of the ``(a, b, rate)`` rows of ``confusion`` (bed -> couch first of all, as in the
   study's failure analysis).
3. *false positive*: an instance outside the six goal categories is labelled a random
   goal category with probability ``false_positive_rate``.

Besides, with probability ``blob_rate`` per frame a disc of background pixels (walls,
floor; radius ``blob_radius`` times the image width) is labelled a random goal
category. All rates 0 give the ground truth back.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields

import torch

from torchnav import keys
from torchnav.categories import (
    BACKGROUND,
    CATEGORIES,
    GOAL_CATEGORIES,
    NUM_CATEGORIES,
    category_id,
)
from torchnav.perception.detector import Detector

NUM_IDS = BACKGROUND + 1
DEFAULT_CONFUSION: tuple[tuple[str, str, float], ...] = (
    ("bed", "couch", 0.15),
    ("couch", "bed", 0.05),
    ("chair", "couch", 0.05),
    ("couch", "chair", 0.05),
    ("potted plant", "vase", 0.05),
)


@dataclass(frozen=True)
class NoiseModel:
    """Error rates of :class:`NoisyDetector` (probabilities per instance and frame).

    Args:
        miss_rate: base miss probability of an instance of the 15 categories.
        category_miss_rate: (category name, rate) pairs overriding ``miss_rate``.
        miss_per_metre: added miss probability per metre of mean depth beyond
            ``near_distance``.
        near_distance: mean depth, metres, up to which distance adds no misses.
        small_fraction: image share below which an instance counts as small (> 0).
        miss_small: added miss probability of a vanishing instance, falling linearly to 0
            at ``small_fraction`` of the image.
        confusion: (true name, detected name, rate) rows; the rates out of a category
            sum to at most 1.
        false_positive_rate: probability that an instance outside the goal categories is
            labelled a random goal category.
        blob_rate: probability per frame of a false-positive disc on background pixels.
        blob_radius: the disc's radius as a fraction of the image width (>= 0).

    Examples:
        >>> from torchnav.categories import category_id
        >>> m = NoiseModel(category_miss_rate=(("cup", 0.5),))
        >>> bed, couch, cup = category_id("bed"), category_id("couch"), category_id("cup")
        >>> round(float(m.confusion_matrix()[bed, couch]), 2), float(m.base_miss()[cup])
        (0.15, 0.5)
    """

    miss_rate: float = 0.1
    category_miss_rate: tuple[tuple[str, float], ...] = ()  # (category, rate) overrides
    miss_per_metre: float = 0.05
    near_distance: float = 1.0
    small_fraction: float = 0.002  # 38 pixels at 160x120
    miss_small: float = 0.3
    confusion: tuple[tuple[str, str, float], ...] = DEFAULT_CONFUSION
    false_positive_rate: float = 0.02
    blob_rate: float = 0.02
    blob_radius: float = 0.05

    def __post_init__(self) -> None:
        rates = {"miss_rate": self.miss_rate, "miss_per_metre": self.miss_per_metre,
                 "miss_small": self.miss_small, "false_positive_rate": self.false_positive_rate,
                 "blob_rate": self.blob_rate}
        rates.update({f"category_miss_rate[{n!r}]": r for n, r in self.category_miss_rate})
        rates.update({f"confusion[{a!r}->{b!r}]": r for a, b, r in self.confusion})
        for name, rate in rates.items():
            if not 0.0 <= rate <= 1.0:
                raise ValueError(f"{name}={rate} must lie in [0, 1]")
        if self.small_fraction <= 0 or self.blob_radius < 0 or self.near_distance < 0:
            raise ValueError(f"small_fraction={self.small_fraction} must be > 0, blob_radius="
                             f"{self.blob_radius} and near_distance={self.near_distance} >= 0")
        rows = self.confusion_matrix().diagonal()
        if bool((rows < -1e-6).any()):
            bad = CATEGORIES[int(rows.argmin())]
            raise ValueError(f"confusion: the rates out of {bad!r} sum to more than 1")

    def base_miss(self) -> torch.Tensor:
        """Return (17,) base miss probabilities by semantic id (0 outside the 15)."""
        out = torch.zeros(NUM_IDS)
        out[:NUM_CATEGORIES] = self.miss_rate
        for name, rate in self.category_miss_rate:
            out[category_id(name)] = rate
        return out

    def confusion_matrix(self) -> torch.Tensor:
        """Return (17, 17) label probabilities P[true, detected] (rows sum to 1)."""
        p = torch.zeros(NUM_IDS, NUM_IDS)
        for a, b, rate in self.confusion:
            p[category_id(a), category_id(b)] += rate
        return p + torch.diag(1.0 - p.sum(1))


def noise_model(options: Mapping) -> NoiseModel:
    """Return the :class:`NoiseModel` of a config's mapping of its fields (lists become
    tuples), naming an unknown field.

    >>> noise_model({"miss_rate": 0.2, "category_miss_rate": [["cup", 0.5]]}).base_miss()[0]
    tensor(0.2000)
    >>> noise_model({"miss": 0.2})
    Traceback (most recent call last):
    ...
    ValueError: detector.options.noise.miss is unknown; allowed: ['miss_rate', ...
    """
    known = [f.name for f in fields(NoiseModel)]
    for key in options:
        if key not in known:
            raise ValueError(f"detector.options.noise.{key} is unknown; allowed: {known}")
    as_tuple = {k: tuple(tuple(r) for r in v) if isinstance(v, (list, tuple)) else v
                for k, v in options.items()}
    return NoiseModel(**as_tuple)


class NoisyDetector(Detector):
    """Simulated detector: see the module doc for the error model; seeded and batched.

    Args:
        noise: the error rates, or a mapping of :class:`NoiseModel` fields (as a config's
            ``detector.options.noise`` gives them, see :func:`noise_model`).
        seed: seed of the generator that draws every fate (one stream per device).

    Examples:
        >>> sem = torch.full((1, 4, 4), 16); sem[0, :2, :2] = 3  # a bed
        >>> inst = torch.zeros(1, 4, 4, dtype=torch.long); inst[0, :2, :2] = 7
        >>> det = NoisyDetector(NoiseModel(miss_rate=0.0, miss_per_metre=0.0, miss_small=0.0,
        ...     confusion=(("bed", "couch", 1.0),), false_positive_rate=0.0, blob_rate=0.0))
        >>> det(sem, inst, torch.full((1, 4, 4, 1), 2.0))[0, 0, 0].item()  # bed seen as couch
        1
    """

    in_keys = (keys.SEMANTIC_GT, keys.INSTANCE_GT, keys.DEPTH)

    def __init__(self, noise: NoiseModel | Mapping = NoiseModel(), seed: int = 0):
        super().__init__()
        if not isinstance(noise, NoiseModel):
            noise = noise_model(noise)
        self.noise, self.seed = noise, seed
        self.register_buffer("miss", noise.base_miss(), persistent=False)
        cdf = noise.confusion_matrix().cumsum(1)
        cdf[:, -1] = 2.0  # every draw in [0, 1) lands on some label
        self.register_buffer("cdf", cdf, persistent=False)
        self.register_buffer("goals", torch.tensor(GOAL_CATEGORIES), persistent=False)
        self._gen: torch.Generator | None = None

    def _rand(self, *shape: int, device: torch.device) -> torch.Tensor:
        if self._gen is None or self._gen.device != device:
            self._gen = torch.Generator(device=device).manual_seed(self.seed)
        return torch.rand(shape, generator=self._gen, device=device)

    def forward(self, semantic_gt: torch.Tensor, instance_gt: torch.Tensor,
                depth: torch.Tensor) -> torch.Tensor:
        nm, dev = self.noise, semantic_gt.device
        b, h, w = semantic_gt.shape
        env = torch.arange(b, device=dev)[:, None, None]
        uid, inv = torch.unique((env << 32) | instance_gt, return_inverse=True)
        n = uid.shape[0]
        flat = inv.view(-1)
        area = torch.bincount(flat, minlength=n).float()
        cat = torch.zeros(n, dtype=torch.long, device=dev).scatter_reduce_(
            0, flat, semantic_gt.reshape(-1), "amax", include_self=False)
        d = depth[..., 0].reshape(-1)
        ok = (d > 0) & torch.isfinite(d)
        dsum = torch.zeros(n, device=dev).index_add_(0, flat, torch.where(ok, d, 0.0))
        dcnt = torch.zeros(n, device=dev).index_add_(0, flat, ok.float())
        dist = dsum / dcnt.clamp_min(1.0)
        p_miss = (self.miss[cat] + nm.miss_per_metre * (dist - nm.near_distance).clamp_min(0)
                  + nm.miss_small * (1 - area / (h * w) / nm.small_fraction).clamp_min(0))
        u = self._rand(4, n, device=dev)
        label = (u[1, :, None] >= self.cdf[cat]).sum(1)
        label = torch.where(u[0] < p_miss.clamp(0, 1), BACKGROUND, label)
        non_goal = (cat >= len(GOAL_CATEGORIES)) & (cat < BACKGROUND)
        fake = self.goals[(u[3] * len(GOAL_CATEGORIES)).long().clamp_max(len(self.goals) - 1)]
        label = torch.where(non_goal & (u[2] < nm.false_positive_rate), fake, label)
        out = torch.where(instance_gt > 0, label[inv], semantic_gt)
        return self._blobs(out, semantic_gt) if nm.blob_rate > 0 else out

    def _blobs(self, out: torch.Tensor, semantic_gt: torch.Tensor) -> torch.Tensor:
        b, h, w = out.shape
        dev = out.device
        u = self._rand(b, 4, device=dev)
        cu, cv = u[:, 0, None, None] * w, u[:, 1, None, None] * h
        cat = self.goals[(u[:, 3] * len(self.goals)).long().clamp_max(len(self.goals) - 1)]
        vv = torch.arange(h, device=dev)[None, :, None] + 0.5
        uu = torch.arange(w, device=dev)[None, None, :] + 0.5
        disc = (uu - cu) ** 2 + (vv - cv) ** 2 <= (self.noise.blob_radius * w) ** 2
        hit = disc & (u[:, 2, None, None] < self.noise.blob_rate) & (semantic_gt == BACKGROUND)
        return torch.where(hit, cat[:, None, None], out)
