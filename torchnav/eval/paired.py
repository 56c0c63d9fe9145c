"""Paired comparison of two policies on the same episodes: a two-sided sign test.

Two policies run on one frozen episode set can be compared episode by episode: A "wins"
an episode that it succeeds on more often than B, "loses" one where the reverse holds.
Under "no difference" each discordant episode is a fair coin, so the exact binomial tail
gives the p value; ties are dropped. A side may be several runs of one stochastic policy
(the same episodes, other seeds; as many on each side): an episode's value is then its
mean over those runs, and the confidence intervals treat the episode, not the run, as
the unit. Beside the sign test it reports the mean SR difference with two 95 %
intervals: over episodes, and resampling houses (episodes of one house are not
independent; :mod:`torchnav.eval.house_bootstrap`).

    python -m torchnav.eval.paired outputs/eval/A outputs/eval/B
    python -m torchnav.eval.paired A-s0,A-s1,A-s2 B-s0,B-s1,B-s2   # seeds pooled per episode

>>> sign_test_p(9, 5)
0.424
>>> compare({0: 1.0, 1: 0.0, 2: 1.0}, {0: 0.0, 1: 0.0, 2: 1.0})
(1, 0, 1.0)
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from math import comb
from pathlib import Path

import torch

from torchnav.eval.house_bootstrap import bootstrap_half_width, house_half_widths
from torchnav.eval.metrics import METRIC_NAMES, summarize
from torchnav.eval.results_store import stored_records
from torchnav.eval.table import markdown_table


def sign_test_p(won: int, lost: int) -> float:
    """Return the two-sided exact sign-test p value of ``won`` against ``lost``, to 3 digits."""
    n, k = won + lost, min(won, lost)
    tail = sum(comb(n, i) for i in range(k + 1)) / 2 ** n
    return round(min(1.0, 2 * tail), 3)


def episode_means(run_dirs: str | Path | Sequence[str | Path],
                  key: str = "success") -> dict[int, float]:
    """Return {episode_index: mean of ``key``} over one or more runs' ``episodes.jsonl``.

    Only episodes that every run holds are kept, so each mean is over all the runs."""
    dirs = [run_dirs] if isinstance(run_dirs, (str, Path)) else list(run_dirs)
    if not dirs:
        raise ValueError("run_dirs: give at least one evaluation run directory")
    runs = []
    for d in dirs:
        path = Path(d) / "episodes.jsonl"
        if not path.exists():
            raise FileNotFoundError(f"run_dir={str(d)!r} holds no episodes.jsonl")
        records, _, _ = stored_records(path.read_text())
        for i, r in records.items():
            if not isinstance(r.get(key), (int, float)):
                raise KeyError(f"key={key}: episode {i} of {path} holds no number for it; "
                               f"it holds {sorted(r)}")
        runs.append({i: float(r[key]) for i, r in records.items()})
    shared = set.intersection(*(set(r) for r in runs))
    return {i: sum(r[i] for r in runs) / len(runs) for i in sorted(shared)}


def compare(a: dict[int, float], b: dict[int, float]) -> tuple[int, int, float]:
    """Return (A won, A lost, p) over the episodes both runs hold."""
    both = sorted(set(a) & set(b))
    if not both:
        raise ValueError("the two runs share no episode_index; compare runs of one split")
    won = sum(a[i] > b[i] for i in both)
    lost = sum(a[i] < b[i] for i in both)
    return won, lost, sign_test_p(won, lost)


def episode_houses(run_dir: str | Path) -> dict[int, str]:
    """Return {episode_index: scene_id} of a run's records (those that name their scene)."""
    records, _, _ = stored_records((Path(run_dir) / "episodes.jsonl").read_text())
    return {i: r["scene_id"] for i, r in records.items() if isinstance(r.get("scene_id"), str)}


def pooled_summary(run_dirs: Sequence[str | Path], episodes: Sequence[int]
                   ) -> dict[str, float | int]:
    """Return :func:`summarize`'s SR, SPL, DTS, D-* (with 95% CIs over ``episodes``, and
    resampling houses where the records name them) of the per-episode means over
    ``run_dirs``."""
    means = {k: episode_means(run_dirs, k) for k in METRIC_NAMES}
    per = {k: torch.tensor([m[i] for i in episodes]) for k, m in means.items()}
    out = summarize(per)
    houses = episode_houses(run_dirs[0])
    if all(i in houses for i in episodes):
        out.update(house_half_widths(per, [houses[i] for i in episodes]))
    return out


def difference(a: dict[int, float], b: dict[int, float], houses: dict[int, str] | None = None
               ) -> dict[str, float]:
    """Return the mean of A - B over the shared episodes with its 95 % half-widths: over
    episodes (``ci``) and, given each episode's house, resampling houses (``ci_house``).

    >>> d = difference({0: 1.0, 1: 1.0, 2: 0.0}, {0: 0.0, 1: 1.0, 2: 0.0})
    >>> round(d["mean"], 3), round(d["ci"], 3)
    (0.333, 0.653)
    """
    both = sorted(set(a) & set(b))
    diff = torch.tensor([a[i] - b[i] for i in both], dtype=torch.float64)
    n = diff.numel()
    out = {"mean": float(diff.mean()),
           "ci": 1.96 * float(diff.std()) / n ** 0.5 if n > 1 else 0.0}
    if houses is not None and all(i in houses for i in both):
        out["ci_house"] = bootstrap_half_width(diff, [houses[i] for i in both])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description="paired sign test of two policies' evaluation runs")
    ap.add_argument("run_a", help="a run directory, or several (one policy, other seeds) "
                                  "joined by commas")
    ap.add_argument("run_b", help="the same for policy B")
    args = ap.parse_args()
    sides = [args.run_a.split(","), args.run_b.split(",")]
    if len(sides[0]) != len(sides[1]):  # a mean of 5 runs ties less often than one run
        ap.error(f"run_a has {len(sides[0])} runs and run_b {len(sides[1])}: pool as many "
                 "seeds on each side, or the sign test is biased")
    sr = [episode_means(s) for s in sides]
    both = sorted(set(sr[0]) & set(sr[1]))
    won, lost, p = compare(*sr)
    rows = [dict(pooled_summary(s, both), name=f"{name} ({len(s)} run{'s' * (len(s) > 1)})")
            for name, s in zip("AB", sides, strict=True)]
    print(markdown_table(rows))
    print(f"{len(both)} shared episodes: A won {won}, lost {lost}, two-sided sign test p = {p}")
    d = difference(*sr, episode_houses(sides[0][0]))
    house = f", resampling houses ± {d['ci_house']:.3f}" if "ci_house" in d else ""
    print(f"SR difference A - B: {d['mean']:+.3f} (95 % over episodes ± {d['ci']:.3f}{house})")


if __name__ == "__main__":
    main()
