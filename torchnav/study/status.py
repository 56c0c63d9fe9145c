"""Where a study stands: each row done / partial / missing with its episode counts.

A row is ``done`` when every run folder holds all the episodes asked for (and, for an RL
row, its training reached the budget), ``missing`` when nothing of it is on disk, and
``partial`` between; a row that cannot run says why (``blocked: ...`` or ``needs
checkpoint ... (missing)``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path

from torchnav.eval.results_store import stored_records
from torchnav.policy.checkpoint import read_checkpoint
from torchnav.sim.episode_source import interleaved_order
from torchnav.sim.episodes import load_split, read_split
from torchnav.study.plan import (
    Job,
    StudySettings,
    row_blocker,
    run_dirs,
    split_of,
    train_dir,
    train_frames,
)
from torchnav.study.tables import Row, Table


@dataclass(frozen=True)
class RowStatus:
    """A row's state, its runs' episode counts (of ``total`` each; an RL row's seeds, then
    its untrained start's) and its training."""

    table: str
    row: str
    state: str  # done | partial | missing | blocked: ... | needs <files> (missing)
    episodes: tuple[int, ...]
    total: int
    training: str = ""
    init_episodes: tuple[int, ...] = ()

    def line(self) -> str:
        """Return the row's status line."""
        head = f"{self.table:>12} {self.row:<28} {self.state:<8}"
        if not self.episodes:
            return head
        counts = "/".join(map(str, self.episodes))
        if self.init_episodes:
            counts += f" (untrained start {'/'.join(map(str, self.init_episodes))})"
        train = f", training {self.training}" if self.training else ""
        return f"{head} episodes {counts} of {self.total}{train}"


def wanted_episodes(split: str, n: int | None = None) -> frozenset[int]:
    """Return the split indices of the first ``n`` episodes a split name or episode file
    hands out (all of them if None): an evaluation capped at ``n`` runs these."""
    episodes = (read_split(split) if split.endswith(".json.gz") else load_split(split)).episodes
    return frozenset(interleaved_order(episodes)[:n])


def stored_count(run_dir: Path, wanted: Collection[int]) -> int:
    """Return how many of the episode indices in ``wanted`` a run folder holds."""
    path = Path(run_dir) / "episodes.jsonl"
    if not path.exists():
        return 0
    records, _, _ = stored_records(path.read_text())
    return sum(i in wanted for i in records)


def pending_jobs(settings: StudySettings, tables: list[Table], jobs: list[Job]) -> list[Job]:
    """Return the ``jobs`` (of ``tables``' rows) that still have work: an evaluation whose
    folder lacks some wanted episode, and a training that one of those reads. A training
    whose evaluations are all complete is not needed again, even where its weights are
    gone (a fresh machine holding the records only: its evaluations would refuse a
    retrained checkpoint anyway)."""
    splits = {t.name: split_of(settings, t) for t in tables}
    wanted = {s: wanted_episodes(s, settings.episodes) for s in set(splits.values())}
    evals = [j for j in jobs if j.recipe == "evaluate"
             and stored_count(j.out_dir, wanted[splits[j.table]]) < len(wanted[splits[j.table]])]
    reads = {str(Path(o.split("=", 1)[1]).parent) for j in evals for o in j.overrides
             if o.startswith("policy.checkpoint=")}
    return [j for j in jobs if j in evals or (j.recipe == "train_ppo" and str(j.out_dir) in reads)]


def training_progress(directory: Path, frames: int) -> tuple[int, int]:
    """Return (iterations done, iterations of a budget of ``frames``) of a training folder
    ((0, 0) before it is started)."""
    cfg_path, ckpt = directory / "config.json", directory / "checkpoint.pt"
    if not cfg_path.exists():
        return 0, 0
    t = json.loads(cfg_path.read_text())["train"]
    need = math.ceil(frames / (t["num_envs"] * t["horizon"]))
    done = read_checkpoint(ckpt, mmap=True)["iteration"] if ckpt.exists() else 0
    return done, need


def row_status(settings: StudySettings, table: Table, row: Row) -> RowStatus:
    """Return the :class:`RowStatus` of one row."""
    split = split_of(settings, table)
    wanted = wanted_episodes(split, settings.episodes)
    total = len(wanted)
    blocker = row_blocker(row)
    if blocker:
        return RowStatus(table.name, row.name, blocker, (), total)
    counts = tuple(stored_count(d, wanted) for d in run_dirs(settings, table, row))
    init = tuple(stored_count(d, wanted) for d in run_dirs(settings, table, row, init=True)) \
        if row.is_rl else ()
    training, trained, done, need = "", True, 0, 0
    if row.is_rl:
        done, need = training_progress(train_dir(settings, row, train_frames(settings, table)),
                                       train_frames(settings, table))
        training = f"{done}/{need} iterations" if need else "not started"
        trained = bool(need) and done >= need
    complete = all(c == total for c in counts + init)
    if row.is_rl and complete and not need:  # records kept, the policy's weights not
        training = "not on disk (its evaluations are complete)"
    if complete and (trained or not need):
        state = "done"
    elif any(counts + init) or (row.is_rl and done):
        state = "partial"
    else:
        state = "missing"
    return RowStatus(table.name, row.name, state, counts, total, training, init)


def study_status(settings: StudySettings, tables: list[Table]) -> list[RowStatus]:
    """Return the status of every row of ``tables``."""
    return [row_status(settings, t, r) for t in tables for r in t.rows.values()]
