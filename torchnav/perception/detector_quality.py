"""A trained detector's measured quality, kept beside its checkpoint.

The training recipes (and ``recipes/detector_quality.py`` for any checkpoint) write
``<checkpoint>.quality.json``: what was measured (``title``: the net, its training and
the held-out frames), the mean IoU and each label's IoU on held-out val-house frames.
The study reads it to show a detector row's quality beside its results; the checkpoint
itself is left untouched (a study run checks its inputs' SHA-256).

>>> import tempfile, torch
>>> from pathlib import Path
>>> from torchnav.perception.learned_detector import LABELS
>>> ckpt = Path(tempfile.mkdtemp()) / "det.pt"
>>> iou = torch.full((len(LABELS),), float("nan")); iou[1], iou[5] = 0.4, 0.25
>>> write_quality(ckpt, "det.pt: a test", {"miou": torch.tensor(0.3), "iou": iou})
>>> print(quality_line(read_quality(ckpt)).replace("; ", "\\n"))
val mIoU 0.300
IoU of the goal categories: chair -, couch 0.40, potted plant -, bed -, toilet -, tv 0.25
>>> read_quality(ckpt.with_name("none.pt")) is None
True
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import torch

from torchnav.categories import GOAL_CATEGORIES
from torchnav.perception.learned_detector import LABELS


def quality_path(checkpoint: str | Path) -> Path:
    """Return the quality file of ``checkpoint`` (``<checkpoint>.quality.json``)."""
    checkpoint = Path(checkpoint)
    return checkpoint.with_name(checkpoint.name + ".quality.json")


def write_quality(checkpoint: str | Path, title: str, scores: dict[str, torch.Tensor]
                  ) -> None:
    """Write ``scores`` (``miou`` and per-label ``iou`` over :data:`LABELS`, as from
    :func:`~torchnav.perception.seg_metrics.segmentation_scores`) beside ``checkpoint``,
    atomically; an undefined IoU (a label absent from the frames) is written as null."""
    iou = {name: None if math.isnan(v) else round(v, 4)
           for name, v in zip(LABELS, scores["iou"].tolist(), strict=True)}
    path = quality_path(checkpoint)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps({"title": title, "miou": round(float(scores["miou"]), 4),
                               "iou": iou}, indent=1))
    os.replace(tmp, path)


def read_quality(checkpoint: str | Path) -> dict | None:
    """Return the quality written beside ``checkpoint``, or None where none was."""
    path = quality_path(checkpoint)
    return json.loads(path.read_text()) if path.exists() else None


def quality_line(quality: dict) -> str:
    """Return the val mIoU and the goal categories' IoU of a quality record, in one line."""
    goals = ", ".join(f"{LABELS[c]} " + ("-" if quality["iou"][LABELS[c]] is None
                                         else f"{quality['iou'][LABELS[c]]:.2f}")
                      for c in GOAL_CATEGORIES)
    return f"val mIoU {quality['miou']:.3f}; IoU of the goal categories: {goals}"
