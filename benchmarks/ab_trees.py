"""Interleaved A/B of two source trees: one worker process per tree, served round by round.

A benchmark checks out the base revision as a git worktree (:func:`base_tree`), starts
one worker per tree with ``PYTHONPATH`` set to it (:func:`interleaved`); each worker
warms up, prints one JSON line, then runs one timed round per newline the parent
writes to its stdin and prints its JSON line (:func:`serve_rounds`). Rounds alternate
between the trees, so load on the machine hits both alike, and the order within a round
alternates too (A B, B A, ...): on these cores the tree that runs second in a round read
about 10 % faster in an A/B of one tree against itself. The per-round ratios, their
median and spread (:func:`ratio_summary`) are the figures to read; use an even number
of rounds.

>>> ratio_summary([2.0, 3.0, 4.0], [1.0, 1.0, 2.0])
'2.00 (spread 2.00..3.00)'
>>> per_round([1.234, 5.0]), per_round([1.234, 5.0], 2)
('1, 5', '1.23, 5.00')
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@contextmanager
def base_tree(rev: str) -> Iterator[Path]:
    """Yield a temporary git worktree of ``rev`` (removed afterwards)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), rev],
                       check=True, capture_output=True)
        try:
            yield tree
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)],
                           check=True, capture_output=True)


def serve_rounds(warm: dict, run_round: Callable[[], dict]) -> None:
    """Worker side: print ``warm``, then one JSON line of ``run_round()`` per stdin line."""
    print(json.dumps(warm), flush=True)
    for _ in sys.stdin:
        print(json.dumps(run_round()), flush=True)


def _start(script: Path, tree: Path, argv: Sequence[str], threads: int) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS=str(threads))
    return subprocess.Popen([sys.executable, str(script), "--worker", *argv], cwd=tree,
                            env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)


def _read(proc: subprocess.Popen) -> dict:
    line = proc.stdout.readline()
    if not line:
        raise SystemExit(f"worker exited with status {proc.wait()}")
    return json.loads(line)


def interleaved(script: Path, trees: dict[str, Path], argv: Sequence[str], rounds: int,
                threads: int = 1) -> tuple[dict[str, dict], dict[str, list[dict]]]:
    """Run ``script --worker *argv`` in each tree; return each tree's warm-up line and
    its round lines. Warm-ups run one tree at a time, so they do not overlap."""
    procs, warm = {}, {}
    try:
        for name, tree in trees.items():
            procs[name] = _start(script, tree, argv, threads)
            warm[name] = _read(procs[name])
        got: dict[str, list[dict]] = {name: [] for name in trees}
        for r in range(rounds):
            order = list(procs.items())
            for name, proc in order[::-1] if r % 2 else order:
                proc.stdin.write("\n")
                proc.stdin.flush()
                got[name].append(_read(proc))
    finally:
        for proc in procs.values():
            proc.stdin.close()
            proc.wait()
    return warm, got


def ratio_summary(this: Sequence[float], base: Sequence[float]) -> str:
    """Return the median of the per-round ratios ``this / base`` and their spread."""
    ratios = [t / b for t, b in zip(this, base, strict=True)]
    return (f"{statistics.median(ratios):.2f} "
            f"(spread {min(ratios):.2f}..{max(ratios):.2f})")


def per_round(values: Sequence[float], digits: int = 0) -> str:
    """Return the per-round figures, comma separated, with ``digits`` decimals."""
    return ", ".join(f"{x:.{digits}f}" for x in values)


def append_table(path: Path, lines: Sequence[str]) -> str:
    """Append a table (its lines and a blank line) to ``path``; return its text."""
    text = "\n".join(lines) + "\n"
    path.parent.mkdir(exist_ok=True)
    with path.open("a") as f:
        f.write(text + "\n")
    return text
