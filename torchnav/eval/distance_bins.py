"""Success rate by start distance: what a benchmark's SR means for short and long
episodes.

>>> rows = [{"geodesic_distance": d, "success": s} for d, s in
...         [(2.0, 1.0), (4.0, 0.0), (7.0, 1.0), (16.0, 0.0)]]
>>> [(b.label, b.episodes, b.sr) for b in success_by_distance(rows)]
[('0-5 m', 2, 0.5), ('5-10 m', 1, 1.0), ('10-15 m', 0, None), ('15+ m', 1, 0.0)]
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class DistanceBin:
    """The episodes whose start distance falls in ``[low, high)`` metres.

    Attributes:
        label: e.g. ``"5-10 m"`` (``"15+ m"`` for the open last bin).
        low: lower edge, metres (inclusive).
        high: upper edge, metres (exclusive; inf for the last bin).
        episodes: number of episodes in the bin.
        sr: their success rate (None for an empty bin).
        ci: 95 % normal-approximation half-width of ``sr`` (None for fewer than 2).
    """

    label: str
    low: float
    high: float
    episodes: int
    sr: float | None
    ci: float | None


def success_by_distance(records: Iterable[dict], edges: Sequence[float] = (5.0, 10.0, 15.0)
                        ) -> list[DistanceBin]:
    """Return one :class:`DistanceBin` per interval between ``edges`` (from 0, the last
    one open), over records with ``geodesic_distance`` (metres) and ``success`` (0/1)."""
    edges = [float(e) for e in edges]
    if not edges or any(b <= a for a, b in zip([0.0, *edges], edges, strict=False)):
        raise ValueError(f"edges={edges} must be increasing and > 0")
    bounds = list(zip([0.0, *edges], [*edges, math.inf], strict=True))
    hits: list[list[float]] = [[] for _ in bounds]
    for r in records:
        d = float(r["geodesic_distance"])
        k = next(i for i, (lo, hi) in enumerate(bounds) if lo <= d < hi)
        hits[k].append(float(r["success"]))
    out = []
    for (lo, hi), h in zip(bounds, hits, strict=True):
        label = f"{lo:g}+ m" if math.isinf(hi) else f"{lo:g}-{hi:g} m"
        n = len(h)
        sr = sum(h) / n if n else None
        ci = 1.96 * math.sqrt(sr * (1 - sr) / (n - 1)) if n > 1 else None
        out.append(DistanceBin(label, lo, hi, n, sr, ci))
    return out
