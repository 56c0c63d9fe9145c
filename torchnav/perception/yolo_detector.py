"""``YoloDetector``: an ultralytics YOLO segmentation model (YOLO11-seg) as a backend.

The checkpoint is whatever ``ultralytics.YOLO`` loads: a trained ``.pt`` (COCO or
fine-tuned) or a model yaml such as ``yolo11n-seg.yaml``, which builds an untrained
net from its definition (nothing is downloaded). Its class names decide the mapping
onto torchnav's categories (:func:`yolo_label_map`): by name (ultralytics' COCO names
are torchnav's), or, for an untrained 80-class model whose names are its indices,
SemExp's COCO mapping over the contiguous 80-class index that YOLO predicts. Frames
are padded (bottom, right, grey as in ultralytics' letterbox) to a multiple of the
model stride, run through the net, filtered by ultralytics' NMS at ``score_threshold``
and ``iou_threshold``, and the masks painted with the Mask R-CNN backend's rule (the
highest-scoring detection wins a pixel). Needs ``pip install torchnav[yolo]``.

>>> yolo_label_map({0: "bed", 1: "cat", 2: "tv"}).tolist()
[3, 16, 5]
"""

from __future__ import annotations

import math
from pathlib import Path

import torch
import torch.nn.functional as F

from torchnav import keys
from torchnav.categories import BACKGROUND, CATEGORIES
from torchnav.perception.detector import Detector
from torchnav.perception.maskrcnn_detector import SEMEXP_COCO_TO_CATEGORY, detections_to_semantic
from torchnav.perception.optional_detectors import require_extra

COCO_CLASSES = 80
PAD_VALUE = 114 / 255  # ultralytics' letterbox grey


def yolo_label_map(names: dict[int, str]) -> torch.Tensor:
    """Return (nc,) torchnav ids of a YOLO model's classes (``BACKGROUND`` if unmapped)."""
    nc = len(names)
    if nc == COCO_CLASSES and all(names[i] == str(i) for i in range(nc)):
        lut = torch.full((nc,), BACKGROUND, dtype=torch.long)
        for index, cat in SEMEXP_COCO_TO_CATEGORY.items():
            lut[index] = cat
        return lut
    ids = {name: i for i, name in enumerate(CATEGORIES)}
    return torch.tensor([ids.get(names[i], BACKGROUND) for i in range(nc)])


class YoloDetector(Detector):
    """YOLO segmentation from a user checkpoint or model yaml; see the module doc.

    Args:
        checkpoint: what ``ultralytics.YOLO`` loads: a ``*-seg`` ``.pt`` file or model
            yaml (required).
        score_threshold: NMS confidence threshold, and the painting threshold, in [0, 1].
        iou_threshold: NMS IoU threshold, in [0, 1].
        max_detections: detections kept per frame after NMS.

    Examples:
        >>> import importlib.util, pytest
        >>> if importlib.util.find_spec("ultralytics") is None:
        ...     pytest.skip("needs pip install torchnav[yolo]")
        >>> YoloDetector("yolo11n-seg.yaml", score_threshold=1.5)
        Traceback (most recent call last):
        ...
        ValueError: score_threshold=1.5 must lie in [0, 1]
    """

    in_keys = (keys.RGB,)

    def __init__(self, checkpoint: str | Path | None = None, score_threshold: float = 0.25,
                 iou_threshold: float = 0.7, max_detections: int = 100):
        super().__init__()
        require_extra("yolo")
        if checkpoint is None:
            raise ValueError("checkpoint=None: the yolo backend needs a YOLO segmentation "
                             "checkpoint (.pt) or model yaml (e.g. yolo11n-seg.yaml)")
        for name, value in (("score_threshold", score_threshold),
                            ("iou_threshold", iou_threshold)):
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name}={value} must lie in [0, 1]")
        from ultralytics import YOLO
        from ultralytics.nn.tasks import SegmentationModel

        model = YOLO(str(checkpoint))
        if not isinstance(model.model, SegmentationModel):
            raise ValueError(f"checkpoint={str(checkpoint)!r}: a {type(model.model).__name__}; "
                             "the yolo backend needs a SegmentationModel (a *-seg model)")
        self.net = model.model.eval()
        self.names = dict(model.names)
        self.stride = int(self.net.stride.max())
        self.score_threshold, self.iou_threshold = score_threshold, iou_threshold
        self.max_detections = max_detections
        self.register_buffer("label_map", yolo_label_map(self.names), persistent=False)

    @torch.no_grad()
    def forward(self, rgb: torch.Tensor) -> torch.Tensor:
        from ultralytics.utils.nms import non_max_suppression
        from ultralytics.utils.ops import process_mask

        h, w = rgb.shape[1:3]
        hp, wp = (math.ceil(s / self.stride) * self.stride for s in (h, w))
        x = F.pad(rgb.permute(0, 3, 1, 2).float().div(255), (0, wp - w, 0, hp - h),
                  value=PAD_VALUE)
        (pred, proto), _ = self.net(x)
        dets = non_max_suppression(pred, self.score_threshold, self.iou_threshold,
                                   max_det=self.max_detections, nc=len(self.names),
                                   end2end=getattr(self.net, "end2end", False))
        outputs = [{"scores": d[:, 4], "labels": d[:, 5].long(),
                    "masks": process_mask(p, d[:, 6:], d[:, :4], (hp, wp), upsample=True)
                    [:, None, :h, :w].float()} for d, p in zip(dets, proto, strict=True)]
        return detections_to_semantic(outputs, self.label_map, self.score_threshold, h, w)
