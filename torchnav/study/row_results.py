"""A row's results from its run folders: per-episode values pooled over seeds, the pooled
metrics with both 95 % intervals, and paired differences on shared episodes.

The paired difference of two rows (or of a linear contrast of several, as in "the larger
map helps Corner more than Frontier") is taken episode by episode over the episodes every
row holds: its mean, its 95 % half-widths over episodes and resampling houses
(:func:`torchnav.eval.paired.difference`), and the two-sided sign test of its positive
against its negative episodes (:func:`torchnav.eval.paired.sign_test_p`).

>>> a = RowData({"success": {0: 1.0, 1: 1.0, 2: 0.0}}, {0: "h1", 1: "h2", 2: "h2"}, [])
>>> b = RowData({"success": {0: 0.0, 1: 1.0, 2: 0.0}}, {0: "h1", 1: "h2", 2: "h2"}, [])
>>> d = contrast([(1, a), (-1, b)], "success")
>>> round(d["mean"], 3), d["won"], d["lost"], d["p"], d["episodes"]
(0.333, 1, 0, 1.0, 3)
>>> seeds = RowData(b.values, b.houses, [[], [], []])  # three runs pooled against none
>>> contrast([(1, a), (-1, seeds)], "success")["p"] is None
True

For the fraction metrics (SR, SPL and their dynamic twins) an interval is never narrower
than the rule of three's ``3 R / n`` (:func:`rule_of_three`; n episodes, R the largest
value one episode can take: 1 for a row or A - B, 2 for an interaction A + D - B - C): a
normal interval from episodes that all tie (a row that succeeds in 50 of 50, two policies
that fail every episode) is degenerate, yet with no such episode in n, up to 3/n of
them may differ at 95 %.

>>> rule_of_three(1, 150), rule_of_three(2, 150)  # A - B within +-0.02 needs n > 150
(0.02, 0.04)
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass
from pathlib import Path

import torch

from torchnav.eval.house_bootstrap import house_half_widths
from torchnav.eval.metrics import METRIC_NAMES, summarize
from torchnav.eval.paired import difference, sign_test_p
from torchnav.eval.results_store import stored_records

METRIC_KEYS = {name: key for key, name in METRIC_NAMES.items()}  # "SR" -> "success"
FRACTIONS = ("SR", "SPL", "D-SR", "D-SPL")  # metrics in [0, 1] per episode


def rule_of_three(largest: float, episodes: int) -> float:
    """Return the least 95 % half-width of a fraction contrast whose episodes lie within
    +-``largest``, over ``episodes`` episodes (``3 * largest / episodes``)."""
    return 3.0 * largest / episodes


@dataclass(frozen=True)
class RowData:
    """A row's per-episode values (metric key -> {episode: mean over runs}), each episode's
    house, and every run's records (for the failure analysis)."""

    values: dict[str, dict[int, float]]
    houses: dict[int, str]
    runs: list[list[dict]]

    @property
    def episodes(self) -> list[int]:
        """The episode indices the row holds, sorted."""
        return sorted(next(iter(self.values.values())))

    def summary(self) -> dict[str, float]:
        """Return SR, SPL, DTS, D-* with ``_ci`` and ``_ci_house`` over the row's episodes."""
        eps = self.episodes
        per = {k: torch.tensor([self.values[k][i] for i in eps]) for k in METRIC_NAMES}
        out = summarize(per)
        if all(i in self.houses for i in eps):
            out.update(house_half_widths(per, [self.houses[i] for i in eps]))
        return out

    @property
    def records(self) -> list[dict]:
        """Every run's episode records (seeds counted apart), for the failure analysis."""
        return [r for run in self.runs for r in run]


def load_row(dirs: Sequence[str | Path], wanted: Collection[int]) -> RowData | None:
    """Return the :class:`RowData` of a row's run folders over the episode indices of
    ``wanted`` that every folder holds, or None when some folder holds none."""
    runs = []
    for d in dirs:
        path = Path(d) / "episodes.jsonl"
        if not path.exists():
            return None
        records, _, _ = stored_records(path.read_text())
        runs.append({i: r for i, r in records.items() if i in wanted})
    shared = sorted(set.intersection(*(set(r) for r in runs)))
    if not shared:
        return None
    values = {k: {i: sum(float(r[i][k]) for r in runs) / len(runs) for i in shared}
              for k in METRIC_NAMES}
    houses = {i: runs[0][i]["scene_id"] for i in shared if "scene_id" in runs[0][i]}
    return RowData(values, houses, [[r[i] for i in shared] for r in runs])


def contrast(terms: Sequence[tuple[float, RowData]], key: str) -> dict[str, float]:
    """Return the paired statistics of ``sum(weight * row)`` of metric ``key`` over the
    episodes all rows hold: ``mean``, ``ci``, ``ci_house``, ``won`` / ``lost`` (episodes
    above / below 0), ``p`` (sign test) and ``episodes``. ``p`` is None where the rows
    pool different numbers of runs (an RL row's seeds against a heuristic's one run): a
    mean of three runs ties less often than one run, so the sign test has no fair null
    there (the mean and intervals stand)."""
    shared = sorted(set.intersection(*(set(r.values[key]) for _, r in terms)))
    if not shared:
        raise ValueError("the rows share no episode: compare rows of one split")
    value = {i: sum(w * r.values[key][i] for w, r in terms) for i in shared}
    zero = dict.fromkeys(shared, 0.0)
    houses = terms[0][1].houses
    out = difference(value, zero, houses if all(i in houses for i in shared) else None)
    won = sum(v > 1e-12 for v in value.values())
    lost = sum(v < -1e-12 for v in value.values())
    fair = len({len(r.runs) for _, r in terms}) == 1
    return {**out, "won": won, "lost": lost, "p": sign_test_p(won, lost) if fair else None,
            "episodes": len(shared)}
