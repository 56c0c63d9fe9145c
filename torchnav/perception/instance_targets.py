"""``instance_targets``: torchvision detection targets from rendered ground truth.

Mask R-CNN (and any torchvision detection model) trains on, per image, a dict of
``boxes`` (N, 4) x1 y1 x2 y2 in pixels, ``labels`` (N,) and ``masks`` (N, H, W). A
rendered frame's ``instance_gt`` separates the objects and ``semantic_gt`` names them;
label ``c + 1`` is category ``c`` of :data:`~torchnav.categories.CATEGORIES` (0 is the
detector's background), and "other" furniture and structure are no instance. Objects
with fewer than ``min_pixels`` visible pixels are left out.

>>> import torch
>>> sem = torch.full((1, 4, 5), 16); inst = torch.zeros(1, 4, 5, dtype=torch.long)
>>> sem[0, 1:3, 1:4] = 0; inst[0, 1:3, 1:4] = 7        # a chair, 2 x 3 pixels
>>> t = instance_targets(sem, inst)[0]
>>> t["boxes"].tolist(), t["labels"].tolist(), t["masks"].shape
([[1.0, 1.0, 4.0, 3.0]], [1], torch.Size([1, 4, 5]))
"""

from __future__ import annotations

import torch

from torchnav.categories import NUM_CATEGORIES


def instance_targets(semantic: torch.Tensor, instance: torch.Tensor,
                     min_pixels: int = 4) -> list[dict[str, torch.Tensor]]:
    """Return one target dict per frame of (B, H, W) ``semantic`` / ``instance`` ids."""
    targets = []
    for sem, inst in zip(semantic.long(), instance.long(), strict=True):
        ids = torch.where(sem < NUM_CATEGORIES, inst, 0)
        uniq, counts = torch.unique(ids, return_counts=True)
        uniq = uniq[(uniq > 0) & (counts >= min_pixels)]
        masks = ids[None] == uniq[:, None, None]  # (N, H, W)
        rows, cols = masks.any(2), masks.any(1)
        h, w = sem.shape
        ar_h, ar_w = torch.arange(h, device=sem.device), torch.arange(w, device=sem.device)
        y1 = torch.where(rows, ar_h, h).amin(1)
        y2 = torch.where(rows, ar_h, -1).amax(1) + 1
        x1 = torch.where(cols, ar_w, w).amin(1)
        x2 = torch.where(cols, ar_w, -1).amax(1) + 1
        first = masks.flatten(1).float().argmax(1)  # one pixel of each instance
        labels = sem.flatten()[first] + 1
        targets.append({"boxes": torch.stack([x1, y1, x2, y2], 1).float(),
                        "labels": labels, "masks": masks.to(torch.uint8)})
    return targets
