"""Per-category segmentation quality of a detector: IoU, precision, recall.

>>> import torch
>>> pred = torch.tensor([[0, 0, 16, 1]]); gt = torch.tensor([[0, 16, 16, 1]])
>>> s = segmentation_scores(confusion_matrix(pred, gt))
>>> round(float(s["iou"][0]), 2), round(float(s["precision"][0]), 2), float(s["recall"][0])
(0.5, 0.5, 1.0)
"""

from __future__ import annotations

import torch

from torchnav.categories import BACKGROUND, NUM_SEMANTIC_CHANNELS

NUM_LABELS = BACKGROUND + 1


def confusion_matrix(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Return (17, 17) int64 pixel counts C[true, predicted] of two id maps."""
    idx = target.reshape(-1).long() * NUM_LABELS + pred.reshape(-1).long()
    return torch.bincount(idx, minlength=NUM_LABELS ** 2).view(NUM_LABELS, NUM_LABELS)


def segmentation_scores(conf: torch.Tensor) -> dict[str, torch.Tensor]:
    """Return per-label ``iou``, ``precision``, ``recall`` (NaN where undefined), the
    ``support`` (true pixels) and ``miou``: the mean IoU over the 16 semantic labels
    (15 categories + other) present in the ground truth."""
    c = conf.double()
    tp = c.diagonal()
    true, predicted = c.sum(1), c.sum(0)
    def div(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
        return torch.where(b > 0, a / b.clamp_min(1), float("nan"))

    iou = div(tp, true + predicted - tp)
    present = true[:NUM_SEMANTIC_CHANNELS] > 0
    return {"iou": iou, "precision": div(tp, predicted), "recall": div(tp, true),
            "support": conf.sum(1), "miou": iou[:NUM_SEMANTIC_CHANNELS][present].mean()}
