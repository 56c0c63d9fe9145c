"""The study's paths, its hydra composition and the benchmarks' report helpers, for the probes.

    from study import RESULTS, compose_config, machine, report_text, write_report

The probes run as scripts (``python studies/ppo_proof_of_learning/probes/<probe>.py``),
so their own folder is on ``sys.path``; this module adds ``benchmarks/`` once, for
``benchmarks/report.py``, and re-exports its helpers. :func:`compose_config` composes a
recipe's config (``torchnav.recipe_config``) with this study's ``conf/`` on the search
path (where run 14's experiment lives), as ``--config-dir studies/ppo_proof_of_learning/conf``
does on a recipe's command line.
"""

from __future__ import annotations

import sys
from pathlib import Path

from omegaconf import DictConfig

from torchnav import recipe_config

ROOT = Path(__file__).resolve().parents[3]
STUDY = ROOT / "studies" / "ppo_proof_of_learning"
RESULTS = STUDY / "results"
STUDY_CONF = STUDY / "conf"
RUN_14 = "experiment=proof_of_learning_beta_free"
# The training envs of the runs the signal probes ran in, whose own configs are gone (the
# README lists where each lived): run 14's config with that run's action and reward.
# Their network specs and training-env options are those of the old configs (compared
# when those were removed); the PPO settings, which no probe reads, are run 14's.
RUN_ENVS = {
    5: [RUN_14, "action=discrete", "~action.goal_distribution"],  # the 4 corners, type 1
    8: [RUN_14, "action.goal_distribution=sigmoid_gaussian", "reward=type2"],
    11: [RUN_14, "action=discrete", "~action.goal_distribution", "reward=type2",
         "action.candidates=[[0.05,0.05],[0.05,0.95],[0.95,0.05],[0.95,0.95],"
         "[0.42,0.42],[0.42,0.58],[0.58,0.42],[0.58,0.58]]"],  # corners and 4 short hops
    12: [RUN_14, "action=frontier", "~action.goal_distribution", "reward=type2"],
    14: [RUN_14],
}

for _shared in (ROOT / "benchmarks", ROOT / "tests"):  # report.py; the tests' bandit
    if str(_shared) not in sys.path:
        sys.path.insert(0, str(_shared))

from report import machine, report_text, write_report  # noqa: E402  (needs the path above)

__all__ = ["RESULTS", "ROOT", "RUN_14", "RUN_ENVS", "STUDY_CONF", "compose_config",
           "machine", "report_text", "write_report"]


def compose_config(name: str, overrides: list[str]) -> DictConfig:
    """Return the ``name`` config (``train_ppo``, ``evaluate``) composed with
    ``overrides``, this study's experiments included."""
    return recipe_config.compose_config(name, overrides, config_dirs=[STUDY_CONF])
