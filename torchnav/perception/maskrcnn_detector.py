"""``MaskRCNNDetector``: torchvision Mask R-CNN R50-FPN with SemExp's category mapping.

SemExp (Chaplot et al. 2020) maps the detections of a COCO Mask R-CNN onto its 15
categories with :data:`SEMEXP_COCO_TO_CATEGORY`, keyed by the **0-based contiguous
index over the 80 COCO "thing" classes** that detectron2 reports (person 0, ...,
bottle 39, cup 41, chair 56, ..., vase 75): not the original COCO category ids (chair
is 62 there) nor torchvision's labels. torchvision's COCO models predict 91 labels,
0 background plus the original COCO ids with gaps, so the mapping is translated
through the names of torchvision's COCO category list (:func:`coco_label_map`).

The checkpoint (a state dict, or a dict holding one under ``"model"``) is either a
COCO model (91 labels: SemExp's mapping) or one fine-tuned on torchnav (16 labels,
background plus the 15 categories in :data:`~torchnav.categories.CATEGORIES` order);
the label count is read from the box predictor. A checkpoint of
``recipes/train_detector.py --architecture maskrcnn_resnet50_fpn`` also carries a
manifest, whose architecture and categories must match. Detections scoring below
``score_threshold`` are dropped; where masks overlap, the higher-scoring detection
wins. Frames are resized by the model to ``min_size`` (default 480, SemExp's 640x480).

>>> import torch
>>> out = {"scores": torch.tensor([0.9, 0.3]), "labels": torch.tensor([62, 65]),
...        "masks": torch.ones(2, 1, 2, 2)}
>>> lut = coco_label_map()
>>> detections_to_semantic([out], lut, 0.5, 2, 2)[0].tolist()  # chair kept, bed too weak
[[0, 0], [0, 0]]
"""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn
from torchvision.models.detection import MaskRCNN, MaskRCNN_ResNet50_FPN_Weights
from torchvision.models.detection.backbone_utils import resnet_fpn_backbone
from torchvision.ops import FrozenBatchNorm2d

from torchnav import keys
from torchnav.categories import BACKGROUND, CATEGORIES, NUM_CATEGORIES
from torchnav.perception.detector import Detector
from torchnav.perception.learned_detector import check_manifest

# SemExp's constants.coco_categories_mapping: contiguous COCO index -> torchnav id
SEMEXP_COCO_TO_CATEGORY: dict[int, int] = {
    56: 0, 57: 1, 58: 2, 59: 3, 61: 4, 62: 5, 60: 6, 69: 7, 71: 8, 72: 9,
    73: 10, 74: 11, 75: 12, 41: 13, 39: 14,
}
COCO_LABELS = 91  # torchvision: background + original COCO ids 1..90
FINETUNED_LABELS: list[str] = ["__background__", *CATEGORIES]  # a fine-tuned model's labels
ARCHITECTURE = "maskrcnn_resnet50_fpn"  # the manifest's name for this backend's network


def coco_label_map() -> torch.Tensor:
    """Return (91,) torchnav ids by torchvision COCO label (``BACKGROUND`` if unmapped)."""
    names = MaskRCNN_ResNet50_FPN_Weights.COCO_V1.meta["categories"]
    things = [n for n in names if n not in ("__background__", "N/A")]  # contiguous 80
    lut = torch.full((len(names),), BACKGROUND, dtype=torch.long)
    for contiguous, cat in SEMEXP_COCO_TO_CATEGORY.items():
        lut[names.index(things[contiguous])] = cat
    return lut


def finetuned_label_map() -> torch.Tensor:
    """Return (16,) torchnav ids of a fine-tuned model's labels (label i+1 = category i)."""
    return torch.cat([torch.tensor([BACKGROUND]), torch.arange(NUM_CATEGORIES)])


def build_maskrcnn(num_classes: int = NUM_CATEGORIES + 1, min_size: int = 480,
                   max_size: int = 640, trainable_layers: int = 5) -> MaskRCNN:
    """Return an untrained Mask R-CNN R50-FPN with ``num_classes`` labels (background too).

    ``trainable_layers`` < 5 freezes the ResNet stem and first stages and uses frozen
    batch norms, as torchvision fine-tunes a pretrained model (its default is 3); 5
    trains everything with ordinary batch norms. The state-dict layout is that of
    torchvision's ``maskrcnn_resnet50_fpn`` either way.
    """
    norm = nn.BatchNorm2d if trainable_layers == 5 else FrozenBatchNorm2d
    backbone = resnet_fpn_backbone(backbone_name="resnet50", weights=None, norm_layer=norm,
                                   trainable_layers=trainable_layers)
    return MaskRCNN(backbone, num_classes, min_size=min_size, max_size=max_size)


def detections_to_semantic(outputs: list[dict[str, torch.Tensor]], label_map: torch.Tensor,
                           score_threshold: float, height: int, width: int,
                           mask_threshold: float = 0.5) -> torch.Tensor:
    """Paint torchvision detection dicts into a (B, H, W) int64 map of torchnav ids.

    Per pixel, the highest-scoring kept detection (score >= ``score_threshold``, label
    mapped, mask > ``mask_threshold``) gives the id; ``BACKGROUND`` elsewhere.

    Args:
        outputs: one dict per frame with ``scores`` (N,), ``labels`` (N,) and ``masks``
            (N, 1, H, W) soft masks, as torchvision's detection models return.
        label_map: (L,) torchnav id of every model label (``BACKGROUND``: dropped).
        score_threshold: detections scoring below it are dropped.
        height: frame height H, pixels.
        width: frame width W, pixels.
        mask_threshold: a mask covers the pixels where it exceeds this value.
    """
    sem = torch.full((len(outputs), height, width), BACKGROUND, dtype=torch.long,
                     device=label_map.device)
    for i, out in enumerate(outputs):
        cat = label_map[out["labels"]]
        keep = (out["scores"] >= score_threshold) & (cat != BACKGROUND)
        if not bool(keep.any()):
            continue
        on = out["masks"][keep, 0] > mask_threshold  # (N, H, W)
        score = torch.where(on, out["scores"][keep, None, None], -1.0)
        best, idx = score.max(0)
        sem[i] = torch.where(best >= 0, cat[keep][idx], BACKGROUND)
    return sem


class MaskRCNNDetector(Detector):
    """Mask R-CNN R50-FPN from a user checkpoint; see the module doc for the mapping.

    Args:
        checkpoint: path of a COCO (91 labels) or torchnav fine-tuned (16 labels) Mask
            R-CNN R50-FPN state dict, bare or under ``"model"`` (required).
        score_threshold: detections scoring below it are dropped, in [0, 1].
        min_size: the model resizes frames so their short side is ``min_size`` pixels.
        max_size: ... and their long side at most ``max_size`` pixels.
        device: device the model is loaded onto (inputs must be on it).

    Examples:
        >>> import os, tempfile
        >>> path = os.path.join(tempfile.mkdtemp(), "maskrcnn.pt")
        >>> torch.save({"roi_heads.box_predictor.cls_score.weight": torch.zeros(5, 1024)}, path)
        >>> MaskRCNNDetector(path)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: checkpoint='...maskrcnn.pt': num_classes=5; expected 91 (COCO) or 16 ...
    """

    in_keys = (keys.RGB,)

    def __init__(self, checkpoint: str | Path | None = None, score_threshold: float = 0.5,
                 min_size: int = 480, max_size: int = 640, device: str = "cpu"):
        super().__init__()
        if checkpoint is None:
            raise ValueError("checkpoint=None: the maskrcnn backend needs a checkpoint file "
                             "(torchvision COCO Mask R-CNN R50-FPN weights or a fine-tuned one)")
        if not 0.0 <= score_threshold <= 1.0:
            raise ValueError(f"score_threshold={score_threshold} must lie in [0, 1]")
        ckpt = torch.load(checkpoint, map_location=device, weights_only=True)
        state = ckpt.get("model", ckpt)
        if "manifest" in ckpt:  # written by recipes/train_detector.py
            check_manifest(ckpt["manifest"], ARCHITECTURE, FINETUNED_LABELS)
        labels = state["roi_heads.box_predictor.cls_score.weight"].shape[0]
        maps = {COCO_LABELS: coco_label_map, NUM_CATEGORIES + 1: finetuned_label_map}
        if labels not in maps:
            raise ValueError(f"checkpoint={str(checkpoint)!r}: num_classes={labels}; expected "
                             f"{COCO_LABELS} (COCO) or {NUM_CATEGORIES + 1} (background + "
                             f"{list(CATEGORIES)})")
        model = build_maskrcnn(labels, min_size, max_size)
        model.load_state_dict(state)
        self.model = model.eval()
        self.score_threshold = score_threshold
        self.register_buffer("label_map", maps[labels](), persistent=False)

    def forward(self, rgb: torch.Tensor) -> torch.Tensor:
        images = list(rgb.permute(0, 3, 1, 2).float().div(255))
        outputs = self.model(images)
        return detections_to_semantic(outputs, self.label_map, self.score_threshold,
                                      rgb.shape[1], rgb.shape[2])
