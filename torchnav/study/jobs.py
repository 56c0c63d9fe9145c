"""Run one job of a study in this process: train (or resume, or reuse) a policy, or
evaluate (or resume) a row.

A training whose ``checkpoint.pt`` reached its budget is reused as it is; an unfinished
one is resumed (``resume=true``); the trainer refuses a folder of another configuration.
An evaluation resumes through :func:`torchnav.evaluation.evaluate` (its ``ResultsStore``
refuses another configuration or benchmark version).
"""

from __future__ import annotations

import torch

from torchnav.evaluation import evaluate
from torchnav.study.nested_compose import nested_config
from torchnav.study.plan import Job
from torchnav.training import PPOTrainer


def run_job(job: Job) -> str:
    """Run ``job``; return a one-line account of what it did."""
    if job.recipe == "evaluate":
        result = evaluate(nested_config("evaluate", job.overrides))
        return f"{job.name}: {result.summary['episodes']} episodes, SR {result.summary['SR']:.3f}"
    cfg = nested_config("train_ppo", [*job.overrides, "resume=true"])
    torch.set_num_threads(cfg.threads)
    trainer = PPOTrainer(cfg)
    if trainer.iteration >= trainer.iterations:
        return f"{job.name}: finished checkpoint reused ({trainer.iteration} iterations)"
    start = trainer.iteration
    trainer.run()
    return f"{job.name}: trained iterations {start}..{trainer.iteration} of {trainer.iterations}"
