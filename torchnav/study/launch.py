"""Check a study's jobs before anything runs, and launch them as hydra multiruns.

Every job's config is composed and checked first (an unknown override or value is named
with its table and row), and every run folder already on disk is checked to hold results
of this benchmark version: a bad row stops the study before any job starts, so nothing
computed is touched. Jobs run as ``recipes/study.py --multirun job=<a>,<b>,...`` through
a hydra launcher (``joblib`` here; ``submitit_local`` / ``submitit_slurm`` with
hydra-submitit-launcher on a cluster), phase 1 (trainings, heuristic evaluations) then
phase 2 (evaluations of the trained policies).
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from torchnav.recipe_config import check_config
from torchnav.sim.house import GENERATOR_VERSION
from torchnav.study.nested_compose import nested_config
from torchnav.study.plan import Job

RECIPE = Path(__file__).resolve().parents[2] / "recipes" / "study.py"


def check_jobs(jobs: Sequence[Job]) -> None:
    """Raise a ``ValueError`` naming the table and row of the first job whose overrides do
    not compose or check, or whose folder holds another benchmark version's results."""
    for job in jobs:
        where = f"table {job.table}, row {job.row} ({job.name})"
        stored = job.out_dir / "config.json"
        if job.recipe == "evaluate" and stored.exists():
            version = json.loads(stored.read_text()).get("benchmark_version", 1)
            if version != GENERATOR_VERSION:
                raise ValueError(f"{where}: {job.out_dir} holds results of benchmark version "
                                 f"{version}; this torchnav runs version {GENERATOR_VERSION}. "
                                 "Nothing was run or changed: move that folder away or pick "
                                 "another out_root")
        try:
            check_config(nested_config(job.recipe, job.overrides), job.recipe)
        except Exception as e:  # hydra's override errors have several types
            raise ValueError(f"{where}: {type(e).__name__}: {e}") from None


def multirun_command(names: Sequence[str], study_overrides: Sequence[str], launcher: str,
                     jobs: int, launcher_overrides: Sequence[str]) -> list[str]:
    """Return the command that runs the named jobs through hydra's multirun."""
    extra = [f"hydra.launcher.n_jobs={jobs}"] if launcher == "joblib" else []
    return [sys.executable, str(RECIPE), "--multirun", *study_overrides,
            "job=" + ",".join(names), f"hydra/launcher={launcher}", *extra,
            *launcher_overrides]


def launch(names: Sequence[str], study_overrides: Sequence[str], launcher: str, jobs: int,
           launcher_overrides: Sequence[str]) -> None:
    """Run the named jobs through the launcher; raise if the multirun fails."""
    if not names:
        return
    cmd = multirun_command(names, study_overrides, launcher, jobs, launcher_overrides)
    rc = subprocess.run(cmd).returncode
    if rc:
        raise RuntimeError(f"the multirun of {len(names)} jobs exited with status {rc}; its "
                           "finished episodes and checkpoints are kept: run the study again "
                           "to resume")
