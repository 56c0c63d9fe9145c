"""Paired comparison of two evaluation runs on the same episodes: a two-sided sign test.

Two policies run on one frozen episode set can be compared episode by episode: A "wins"
an episode that it succeeds on and B fails, "loses" one where the reverse holds. Under
"no difference" each discordant episode is a fair coin, so the exact binomial tail gives
the p value; ties are dropped.

    python -m torchnav.eval.paired outputs/eval/A outputs/eval/B

>>> sign_test_p(9, 5)
0.424
>>> compare({0: 1.0, 1: 0.0, 2: 1.0}, {0: 0.0, 1: 0.0, 2: 1.0})
(1, 0, 1.0)
"""

from __future__ import annotations

import argparse
import json
from math import comb
from pathlib import Path


def sign_test_p(won: int, lost: int) -> float:
    """Return the two-sided exact sign-test p value of ``won`` against ``lost``, to 3 digits."""
    n, k = won + lost, min(won, lost)
    tail = sum(comb(n, i) for i in range(k + 1)) / 2 ** n
    return round(min(1.0, 2 * tail), 3)


def successes(run_dir: str | Path) -> dict[int, float]:
    """Return {episode_index: success} of an evaluation run's ``episodes.jsonl``."""
    path = Path(run_dir) / "episodes.jsonl"
    if not path.exists():
        raise FileNotFoundError(f"run_dir={str(run_dir)!r} holds no episodes.jsonl")
    recs = (json.loads(line) for line in path.read_text().splitlines() if line.strip())
    return {int(r["episode_index"]): float(r["success"]) for r in recs}


def compare(a: dict[int, float], b: dict[int, float]) -> tuple[int, int, float]:
    """Return (A won, A lost, p) over the episodes both runs hold."""
    both = sorted(set(a) & set(b))
    if not both:
        raise ValueError("the two runs share no episode_index; compare runs of one split")
    won = sum(a[i] > b[i] for i in both)
    lost = sum(a[i] < b[i] for i in both)
    return won, lost, sign_test_p(won, lost)


def main() -> None:
    ap = argparse.ArgumentParser(description="paired sign test of two evaluation runs")
    ap.add_argument("run_a")
    ap.add_argument("run_b")
    args = ap.parse_args()
    a, b = successes(args.run_a), successes(args.run_b)
    won, lost, p = compare(a, b)
    n = len(set(a) & set(b))
    print(f"{n} shared episodes: SR {sum(a[i] for i in a if i in b) / n:.3f} vs "
          f"{sum(b[i] for i in b if i in a) / n:.3f}; A won {won}, lost {lost}, "
          f"two-sided sign test p = {p}")


if __name__ == "__main__":
    main()
