"""``RFDETRDetector``: Roboflow's RF-DETR-Seg instance segmentation as a backend.

The model is one of RF-DETR's segmentation sizes (``model_size`` nano ... 2xlarge,
:data:`MODEL_SIZES`) with the weights of a user checkpoint (a COCO ``rf-detr-seg-*.pt``
or a fine-tuned one; ``rfdetr`` loads it and reads its class names), or untrained
(``untrained=True``, for tests: nothing is downloaded either way). Frames go through
RF-DETR's own ``predict`` (its resize to the model resolution, its post-processing at
``score_threshold``, masks at frame size); each detection's class *name* decides its
torchnav category (:func:`rfdetr_category_ids`; COCO's names are torchnav's), which
covers both of RF-DETR's labelling modes (sparse COCO ids for COCO checkpoints, indices
into the class names for fine-tuned ones). Masks are painted with the Mask R-CNN
backend's rule (the highest-scoring detection wins a pixel). SAM2 masks from boxes,
which the study mentions as an option, are not implemented. Needs
``pip install torchnav[rfdetr]``.

>>> rfdetr_category_ids(["bed", "cat", "tv"]).tolist()
[3, 16, 5]
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import torch

from torchnav import keys
from torchnav.categories import BACKGROUND, CATEGORIES
from torchnav.perception.detector import Detector
from torchnav.perception.maskrcnn_detector import detections_to_semantic
from torchnav.perception.optional_detectors import require_extra

MODEL_SIZES: dict[str, str] = {
    "nano": "RFDETRSegNano", "small": "RFDETRSegSmall", "medium": "RFDETRSegMedium",
    "large": "RFDETRSegLarge", "xlarge": "RFDETRSegXLarge", "2xlarge": "RFDETRSeg2XLarge",
}
IDENTITY = torch.arange(BACKGROUND + 1)  # detections carry torchnav ids already


def rfdetr_category_ids(names: Sequence[str]) -> torch.Tensor:
    """Return torchnav ids of class ``names`` (``BACKGROUND`` where unmapped)."""
    ids = {name: i for i, name in enumerate(CATEGORIES)}
    return torch.tensor([ids.get(str(n), BACKGROUND) for n in names], dtype=torch.long)


class RFDETRDetector(Detector):
    """RF-DETR-Seg from a user checkpoint (or untrained); see the module doc.

    Args:
        checkpoint: path of an RF-DETR-Seg checkpoint file (COCO or fine-tuned); None
            only with ``untrained=True``.
        model_size: one of :data:`MODEL_SIZES` (``"nano"`` ... ``"2xlarge"``).
        score_threshold: detections scoring below it are dropped, in [0, 1].
        untrained: build the model without weights (tests); needs ``checkpoint=None``.
        device: device the model runs on.

    Examples:
        >>> import importlib.util, pytest
        >>> if importlib.util.find_spec("rfdetr") is None:
        ...     pytest.skip("needs pip install torchnav[rfdetr]")
        >>> RFDETRDetector("missing.pt")
        Traceback (most recent call last):
        ...
        FileNotFoundError: checkpoint='missing.pt' is not a file
    """

    in_keys = (keys.RGB,)

    def __init__(self, checkpoint: str | Path | None = None, model_size: str = "nano",
                 score_threshold: float = 0.5, untrained: bool = False, device: str = "cpu"):
        super().__init__()
        require_extra("rfdetr")
        if model_size not in MODEL_SIZES:
            raise ValueError(f"model_size={model_size!r} is unknown; allowed: "
                             f"{list(MODEL_SIZES)}")
        if (checkpoint is None) != untrained:
            raise ValueError(f"checkpoint={checkpoint!r}, untrained={untrained}: give an "
                             "RF-DETR-Seg checkpoint file, or untrained=True (and no file)")
        if not 0.0 <= score_threshold <= 1.0:
            raise ValueError(f"score_threshold={score_threshold} must lie in [0, 1]")
        if checkpoint is not None and not Path(checkpoint).is_file():  # rfdetr would
            raise FileNotFoundError(f"checkpoint={str(checkpoint)!r} is not a file")  # download
        import rfdetr

        weights = None if untrained else str(checkpoint)
        self.model = getattr(rfdetr, MODEL_SIZES[model_size])(pretrain_weights=weights,
                                                             device=device)
        self.score_threshold = score_threshold

    @torch.no_grad()
    def forward(self, rgb: torch.Tensor) -> torch.Tensor:
        h, w = rgb.shape[1:3]
        images = list(rgb.permute(0, 3, 1, 2).float().div(255))
        dets = self.model.predict(images, threshold=self.score_threshold,
                                  include_source_image=False)
        dets = dets if isinstance(dets, list) else [dets]
        outputs = [{"scores": torch.as_tensor(d.confidence, dtype=torch.float32),
                    "labels": rfdetr_category_ids(d.data.get("class_name", [])),
                    "masks": torch.as_tensor(d.mask)[:, None].float()} for d in dets]
        outputs = [{k: v.to(rgb.device) for k, v in out.items()} for out in outputs]
        return detections_to_semantic(outputs, IDENTITY.to(rgb.device), self.score_threshold,
                                      h, w)
