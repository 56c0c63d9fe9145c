"""Carry the study's evaluation records and detector checkpoints between machines.

``outputs/`` is not tracked, and a fresh machine starts without it; this study's rows
take CPU-days, so their records are kept here in the repository and restored before a
study resumes:

    python studies/test_split_tables/sync_records.py restore   # records -> outputs/
    python recipes/study.py table=perception                   # resumes every row
    python studies/test_split_tables/sync_records.py save      # outputs/ -> records

Per run folder it copies ``config.json`` and ``episodes.jsonl``; a file is copied only
where the destination lacks it or holds fewer complete lines (a records file only
grows), so neither direction loses episodes. Checkpoints (``outputs/detector_*.pt``,
the YOLO one) are copied where the destination lacks them and refused where both
differ; their quality files (``<checkpoint>.quality.json``) where they differ. ``save``
also keeps each PPO training's learning curve (``outputs/study/train/<run>/``: its
``config.json``, ``curve.png`` and logged scalars, where it has logged more iterations
than the copy), not its weights (a ViT-Base policy is 350 MB): ``restore`` leaves them,
and an RL row resumes only after its training has run again.
"""

from __future__ import annotations

import filecmp
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
PAIRS = {"evals": ("outputs/study/evals", "records/evals"),
         "checkpoints": ("outputs", "records/checkpoints"),
         "trainings": ("outputs/study/train", "records/trainings")}
CHECKPOINTS = ("detector_A.pt", "detector_B.pt", "yolo11n_seg_A.pt")


def complete_lines(path: Path) -> int:
    """Return the number of newline-terminated lines of ``path`` (0 if missing)."""
    return path.read_bytes().count(b"\n") if path.exists() else 0


def copy_runs(src: Path, dst: Path) -> int:
    """Copy each run's config and longer records from ``src`` to ``dst``; return files copied."""
    copied = 0
    for records in sorted(src.glob("*/*/episodes.jsonl")):
        run = records.parent.relative_to(src)
        (dst / run).mkdir(parents=True, exist_ok=True)
        for name in ("config.json", "episodes.jsonl"):
            a, b = src / run / name, dst / run / name
            if a.exists() and (not b.exists() or complete_lines(a) > complete_lines(b)):
                shutil.copyfile(a, b)
                copied += 1
    return copied


def copy_checkpoints(src: Path, dst: Path) -> int:
    """Copy the detector checkpoints ``dst`` lacks (raise if both hold different ones) and
    their quality files where they differ (a quality file is a reading: the copied one
    wins)."""
    copied = 0
    for name in CHECKPOINTS:
        a, b = src / name, dst / name
        qa, qb = src / f"{name}.quality.json", dst / f"{name}.quality.json"
        if qa.exists() and not (qb.exists() and filecmp.cmp(qa, qb, shallow=False)):
            dst.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(qa, qb)
            copied += 1
        if not a.exists():
            continue
        if b.exists() and not filecmp.cmp(a, b, shallow=False):
            raise SystemExit(f"{b} and {a} differ: a run's records belong to one of them; "
                             "move one away by hand")
        if not b.exists():
            dst.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(a, b)
            copied += 1
    return copied


def copy_trainings(src: Path, dst: Path) -> int:
    """Copy each training's config, curve and scalars from ``src`` to ``dst`` where ``src``
    has logged more iterations; return the files copied."""
    copied = 0
    for reward in sorted(src.glob("*/logs/scalars/reward.csv")):
        run = reward.parents[2].relative_to(src)
        if complete_lines(reward) <= complete_lines(dst / run / "logs/scalars/reward.csv"):
            continue
        files = [src / run / "config.json", src / run / "curve.png",
                 *sorted((src / run / "logs/scalars").glob("*.csv"))]
        for a in (f for f in files if f.exists()):
            b = dst / a.relative_to(src)
            b.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(a, b)
            copied += 1
    return copied


COPIES = {"evals": copy_runs, "checkpoints": copy_checkpoints, "trainings": copy_trainings}


def main(direction: str) -> None:
    if direction not in ("save", "restore"):
        raise SystemExit(f"direction={direction!r}; allowed: 'save', 'restore'")
    for kind, (outputs, kept) in PAIRS.items():
        src, dst = REPO / outputs, HERE / kept
        if direction == "restore":
            if kind == "trainings":  # curves only: the weights are not kept
                continue
            src, dst = dst, src
        n = COPIES[kind](src, dst)
        print(f"{direction} {kind}: {n} files copied to {dst.relative_to(REPO)}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "")
