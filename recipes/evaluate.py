"""Evaluate a navigation chain on a benchmark split; print and save the metrics table.

    python recipes/evaluate.py                       # frontier + gt detector, val_mini
    python recipes/evaluate.py eval=val              # the full 1000-episode split
    python recipes/evaluate.py policy=corner enhance=no_untrap mapping=m480
    python recipes/evaluate.py policy=rl policy.checkpoint=outputs/train/<run>/policy.pt

Configuration: conf/evaluate/ (and the stage groups of conf/stages/). The work is
:func:`torchnav.evaluation.evaluate` (results in ``out_dir``, resumable; see there).
"""

from __future__ import annotations

from omegaconf import DictConfig

from torchnav.evaluation import evaluate
from torchnav.recipe_errors import recipe_main


@recipe_main(config_path="../conf/evaluate", config_name="evaluate")
def main(cfg: DictConfig) -> None:
    print(evaluate(cfg).report)


if __name__ == "__main__":
    main()
