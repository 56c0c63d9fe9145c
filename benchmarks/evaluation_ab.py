"""Evaluation A/B: this checkout's ``recipes/evaluate.py`` against a git revision's, interleaved.

    python benchmarks/evaluation_ab.py --base 5aac8d4                # val_mini, 16 episodes
    python benchmarks/evaluation_ab.py --base HEAD~1 --episodes 50 --rounds 3 -- eval.num_envs=16

Each round runs the evaluation recipe once in each tree (a fresh process, one torch
thread, the same overrides), alternating, so load on the machine hits both alike; the
figure is the recipe's own low-level steps/s (timed around the episode loop). The
per-episode records of the two trees must be identical. Prints a table and writes
``benchmarks/results/evaluation_ab.txt``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from report import machine, write_report

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).parent / "results" / "evaluation_ab.txt"


def run_once(tree: Path, out: Path, episodes: int, overrides: list[str]) -> float:
    """Run the recipe of ``tree`` into ``out``; return its low-level steps/s."""
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1")
    cmd = [sys.executable, str(tree / "recipes" / "evaluate.py"), f"out_dir={out}",
           f"eval.num_episodes={episodes}", "progress=false", "threads=1", *overrides]
    text = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True,
                          check=True).stdout
    return float(re.search(r"\((\d+) steps/s", text).group(1))


def records(out: Path) -> list[dict]:
    """Return a run's per-episode records, by episode index."""
    rows = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines() if x]
    return sorted(rows, key=lambda r: r["episode_index"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--base", required=True, help="git revision to compare against")
    parser.add_argument("--episodes", type=int, default=16)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("overrides", nargs="*", help="evaluate.py overrides for both trees")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base),
                        args.base], check=True, capture_output=True)
        try:
            speed = {"base": [], "this": []}
            for r in range(args.rounds):
                for name, tree in (("base", base), ("this", ROOT)):
                    out = Path(tmp) / f"{name}{r}"
                    speed[name].append(run_once(tree, out, args.episodes, args.overrides))
            same = records(Path(tmp) / "base0") == records(Path(tmp) / "this0")
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)],
                           check=True, capture_output=True)
    med = {k: statistics.median(v) for k, v in speed.items()}
    rows = [[k, ", ".join(f"{x:.0f}" for x in v), f"{med[k]:.0f}"] for k, v in speed.items()]
    rows.append(["this / base", "", f"{med['this'] / med['base']:.2f}"])
    title = (f"evaluation A/B against {args.base}: {args.episodes} episodes, overrides "
             f"{args.overrides or 'none'}, 1 thread each, {machine()}; per-episode records "
             f"identical: {same}")
    print(write_report(RESULTS, title, ["tree", "low-level steps/s per round", "median"], rows))
    if not same:
        raise SystemExit("per-episode records differ between the trees")


if __name__ == "__main__":
    main()
