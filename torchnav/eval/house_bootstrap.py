"""95 % intervals that resample houses: a cluster bootstrap.

Episodes of one house share its layout, size and objects, so they are not independent
draws: an interval of ``1.96 s / sqrt(n)`` over episodes understates how much a metric
would move on other houses. Each bootstrap replicate draws the houses with replacement,
each with all its episodes, and takes the mean over the drawn episodes. The interval is
the 2.5-97.5 % percentile range of the replicates; :func:`house_half_widths` reports half
its width (``<name>_ci_house``, beside the per-episode ``<name>_ci`` of
:func:`~torchnav.eval.metrics.summarize`). Replicates are seeded, so a summary is
reproducible.

Houses only, not episodes again inside each drawn house: a house's mean already varies
with the episodes it happened to get, so the spread of the house means carries both
levels of variance, and resampling the episodes too counts the within-house part twice
(Davison & Hinkley, *Bootstrap Methods and their Application*, 1997, sec. 3.8). With two
episodes per house (a capped run) that overstated the half-width by up to ~40 %.

>>> import torch
>>> values = torch.tensor([1.0] * 10 + [0.0] * 10)  # one house all success, one all failure
>>> houses = ["a"] * 10 + ["b"] * 10
>>> round(bootstrap_half_width(values, houses), 2)  # the mean can be 0, 0.5 or 1
0.5
>>> round(bootstrap_half_width(values, [str(i) for i in range(20)]), 2)  # 1.96 s / sqrt(n): 0.22
0.2
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from torchnav.eval.metrics import METRIC_NAMES

REPLICATES = 2000


def bootstrap_half_width(values: torch.Tensor, houses: Sequence[str],
                         replicates: int = REPLICATES, seed: int = 0) -> float:
    """Return half the width of the 95 % house-bootstrap interval of ``values``' mean.

    Args:
        values: (E,) per-episode values.
        houses: the house (scene id) of each episode.
        replicates: bootstrap replicates.
        seed: seed of the resampling.
    """
    values = torch.as_tensor(values, dtype=torch.float64).reshape(-1)
    if len(houses) != values.numel():
        raise ValueError(f"houses: {len(houses)} entries for {values.numel()} episodes")
    names = sorted(set(houses))
    index = {h: i for i, h in enumerate(names)}
    house = torch.tensor([index[h] for h in houses])
    sums = torch.bincount(house, weights=values, minlength=len(names))
    counts = torch.bincount(house, minlength=len(names)).double()
    gen = torch.Generator().manual_seed(seed)
    picked = torch.randint(len(names), (replicates, len(names)), generator=gen)  # houses
    means = sums[picked].sum(1) / counts[picked].sum(1)
    lo, hi = torch.quantile(means, torch.tensor([0.025, 0.975], dtype=torch.float64))
    return float(hi - lo) / 2


def house_half_widths(per_episode: dict[str, torch.Tensor], houses: Sequence[str],
                      seed: int = 0) -> dict[str, float]:
    """Return ``<name>_ci_house`` for SR, SPL, DTS, D-SR, D-SPL, D-DTS of per-episode
    metrics (the keys of :data:`~torchnav.eval.metrics.METRIC_NAMES`)."""
    return {f"{name}_ci_house": bootstrap_half_width(per_episode[key], houses, seed=seed)
            for key, name in METRIC_NAMES.items()}
