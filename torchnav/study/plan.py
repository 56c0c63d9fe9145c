"""The jobs of a study: each row's training (RL rows) and evaluations, with their folders.

A heuristic row is one evaluation; an RL row is one training (shared by every row that
names the same ``train`` overrides and budget) and, per seed, an evaluation of the trained
policy and one of its untrained start (``policy_init.pt``, the learning check). Jobs of
phase 1 (trainings, heuristic evaluations) need nothing; phase 2 (RL evaluations) needs
the trainings. Folders: ``<root>/evals/<row config>/s<seed>`` (``init_s<seed>`` for the
untrained start) and ``<out_root>/train/<name>-f<frames>``; ``<root>`` is ``out_root``
on the tables' own splits and ``<out_root>_<split>`` under a ``split=`` override. An
evaluation folder is named by what the evaluation runs (split, the row's overrides, the
training), not by its table, so rows of several tables that run the same evaluation
(Table 1's Frontier row with ground truth at 480 aug. and A3's default) share one run.

>>> from torchnav.study.tables import load_table
>>> s = StudySettings(out_root="out", rl_seeds=(0, 1))
>>> jobs = study_jobs(s, [load_table("ppo_clip")])
>>> [j.name for j in jobs][:3]
['train.ppo_clip_0_2-f2000', 'train.ppo_clip_0_001-f2000', 'eval.ppo_clip.clip_0_2.s0']
>>> [o for o in jobs[2].overrides if o.startswith(("eval=", "policy.checkpoint"))]
['eval=test', 'policy.checkpoint=out/train/ppo_clip_0_2-f2000/policy.pt']
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from pathlib import Path

from torchnav.study.tables import Row, Table

EVAL_GROUP_SPLITS = ("test", "val", "val_mini", "multifloor_val")  # conf/evaluate/eval/


@dataclass(frozen=True)
class StudySettings:
    """What ``conf/study/study.yaml`` says about every row (the table files say the rest).

    Args:
        split: the split of every table that names none (None: ``test``).
        episodes: ``eval.num_episodes`` of each evaluation (None: the whole split).
        eval_overrides: overrides added to every evaluation.
        train_overrides: overrides added to every training.
        train_frames: the PPO budget of RL rows (None: each table's ``train_frames``).
        rl_seeds: seeds each RL row is evaluated at (pooled per episode).
        out_root: the study's output folder.
        threads: torch threads of each job.
    """

    split: str | None = None
    episodes: int | None = None
    eval_overrides: tuple[str, ...] = ()
    train_overrides: tuple[str, ...] = ()
    train_frames: int | None = None
    rl_seeds: tuple[int, ...] = (0, 1, 2)
    out_root: str = "outputs/study"
    threads: int = 1


@dataclass(frozen=True)
class Job:
    """One hydra multirun job: a training or an evaluation."""

    name: str
    recipe: str  # "train_ppo" | "evaluate"
    overrides: tuple[str, ...]
    out_dir: Path
    phase: int
    table: str = ""
    row: str = ""


def split_of(settings: StudySettings, table: Table) -> str:
    """Return the split a table's evaluations run on."""
    return table.split or settings.split or "test"


def study_root(settings: StudySettings) -> Path:
    """Return the folder of the study's tables and findings (``out_root``, or
    ``<out_root>_<split>`` under a ``split=`` override)."""
    if settings.split is None:
        return Path(settings.out_root)
    safe = re.sub(r"[^A-Za-z0-9_]+", "_", Path(settings.split).name.removesuffix(".json.gz"))
    return Path(f"{settings.out_root}_{safe}")


def table_dir(settings: StudySettings, table: Table) -> Path:
    """Return the folder of a table's runs and written tables (a table with its own split
    keeps ``out_root`` under a ``split=`` override)."""
    return (Path(settings.out_root) if table.split else study_root(settings)) / table.name


def train_frames(settings: StudySettings, table: Table) -> int:
    """Return the PPO budget (high-level frames) of a table's RL rows."""
    return settings.train_frames or table.train_frames


def train_dir(settings: StudySettings, row: Row, frames: int) -> Path:
    """Return the training folder of an RL row (named by its train overrides and budget)."""
    name = "_".join(o.split("=", 1)[-1] for o in row.train) or "default"
    return Path(settings.out_root) / "train" / f"{re.sub(r'[^A-Za-z0-9_]+', '_', name)}-f{frames}"


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]+", "_", text).strip("_")


def eval_dir(settings: StudySettings, table: Table, row: Row) -> Path:
    """Return the folder of a row's evaluations, named by what they run: the row's
    override values and a hash of the split, every override and the training folder, so
    equal evaluations of different tables share it.

    >>> from torchnav.study.tables import load_table
    >>> s = StudySettings(out_root="out")
    >>> a3, t1 = load_table("frontier"), load_table("perception")
    >>> eval_dir(s, a3, a3.rows["default"]) == eval_dir(s, t1, t1.rows["f_gt_480_aug"])
    True
    >>> eval_dir(s, a3, a3.rows["default"]).parent
    PosixPath('out/evals')
    """
    split = eval_split_overrides(split_of(settings, table), None)
    train = str(train_dir(settings, row, train_frames(settings, table))) if row.is_rl else ""
    key = "\n".join([*split, *row.eval, *settings.eval_overrides, train])
    values = [o.split("=", 1)[-1] for o in row.eval]
    name = _slug("_".join([Path(train).name, *values] if train else values))[:80] or "default"
    digest = hashlib.sha256(key.encode()).hexdigest()[:8]
    return table_dir(settings, table).parent / "evals" / f"{name}-{digest}"


def run_dirs(settings: StudySettings, table: Table, row: Row, init: bool = False) -> list[Path]:
    """Return a row's evaluation folders: one per seed (RL), or one (heuristic)."""
    base = eval_dir(settings, table, row)
    if not row.is_rl:
        return [base / "s0"]
    return [base / f"{'init_' if init else ''}s{s}" for s in settings.rl_seeds]


def eval_split_overrides(split: str, episodes: int | None) -> list[str]:
    """Return the overrides that pick ``split`` (a split name or an episode file)."""
    out = [f"eval={split}"] if split in EVAL_GROUP_SPLITS else ["eval=test", f"eval.split={split}"]
    return out + ([f"eval.num_episodes={episodes}"] if episodes else [])


def row_blocker(row: Row) -> str | None:
    """Return why a row cannot run now (``blocked``, or a file it needs is missing), or None."""
    if row.blocked:
        return f"blocked: {row.blocked}"
    missing = [p for p in row.needs if not Path(p).exists()]
    return f"needs {', '.join(missing)} (missing)" if missing else None


def study_jobs(settings: StudySettings, tables: list[Table]) -> list[Job]:
    """Return every job of the rows of ``tables`` that can run (trainings first, each
    once), in launch order; rows with a :func:`row_blocker` are left out."""
    trains: dict[Path, Job] = {}
    evals: list[Job] = []
    common = ["progress=false", f"threads={settings.threads}"]
    for table in tables:
        split = eval_split_overrides(split_of(settings, table), settings.episodes)
        frames = train_frames(settings, table)
        for row in table.rows.values():
            if row_blocker(row):
                continue
            if not row.is_rl:
                out = run_dirs(settings, table, row)[0]
                evals.append(Job(f"eval.{table.name}.{row.name}.s0", "evaluate",
                                 (*split, *row.eval, *settings.eval_overrides, *common,
                                  f"out_dir={out}"), out, 1, table.name, row.name))
                continue
            tdir = train_dir(settings, row, frames)
            trains.setdefault(tdir, Job(
                f"train.{tdir.name}", "train_ppo",
                (*row.train, "train.eval_every=0", *settings.train_overrides,
                 f"train.total_frames={frames}", *common, f"out_dir={tdir}"), tdir, 1,
                table.name, row.name))
            for init in (False, True):
                ckpt = tdir / ("policy_init.pt" if init else "policy.pt")
                for seed, out in zip(settings.rl_seeds, run_dirs(settings, table, row, init),
                                     strict=True):
                    evals.append(Job(
                        f"{'init' if init else 'eval'}.{table.name}.{row.name}.s{seed}",
                        "evaluate", (*split, *row.eval, "policy=rl",
                                     f"policy.checkpoint={ckpt}", f"seed={seed}",
                                     *settings.eval_overrides, *common, f"out_dir={out}"),
                        out, 2, table.name, row.name))
    unique: dict[Path, Job] = {}
    for job in evals:
        unique.setdefault(job.out_dir, job)  # the first row of each shared run runs it
    return [*trains.values(), *sorted(unique.values(), key=lambda j: j.phase)]
