"""``LearnedDetector``: a torchvision segmentation network trained on rendered frames.

Architecture: LR-ASPP MobileNetV3-Large by default. It is the cheapest torchvision
segmentation model (3.2 M parameters; tens of ms per 160x120 frame on one CPU core, so
it can train in minutes on this machine and run inside the navigation loop), and its
16x-strided head still resolves the small objects (cups, books) at 160x120.
``deeplabv3_mobilenet_v3_large`` is the heavier alternative. The network predicts,
per pixel, :data:`LABELS`: the 15 categories, "other" and background (ids 0..16 of
:mod:`torchnav.categories`).

A checkpoint (written by ``recipes/train_detector.py``) is a dict with ``"model"``
(the state dict) and ``"manifest"``: ``architecture``, ``categories`` (:data:`LABELS`),
``input_size`` [H, W], ``appearance_domain`` and ``val_miou``. Loading checks the
architecture and the categories and raises ``ValueError`` naming the field that
differs. Frames of another size are resized to ``input_size`` and the prediction
back, so the network sees objects at the scale it was trained on.
"""

from __future__ import annotations

import os
from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn
from torchvision.models import segmentation

from torchnav import keys
from torchnav.categories import BACKGROUND, CATEGORIES
from torchnav.perception.detector import Detector

LABELS: tuple[str, ...] = (*CATEGORIES, "other", "background")
ARCHITECTURES = ("lraspp_mobilenet_v3_large", "deeplabv3_mobilenet_v3_large")
MEAN = (0.485, 0.456, 0.406)  # ImageNet statistics, as torchvision's backbones expect
STD = (0.229, 0.224, 0.225)


def build_network(architecture: str = "lraspp_mobilenet_v3_large") -> nn.Module:
    """Return an untrained ``architecture`` predicting ``len(LABELS)`` classes."""
    if architecture not in ARCHITECTURES:
        raise ValueError(f"architecture={architecture!r} is unknown; allowed: "
                         f"{list(ARCHITECTURES)}")
    kw = dict(weights=None, weights_backbone=None, num_classes=len(LABELS))
    if architecture.startswith("deeplabv3"):
        kw["aux_loss"] = False
    return getattr(segmentation, architecture)(**kw)


def make_manifest(architecture: str, input_size: tuple[int, int], appearance_domain: str,
                  val_miou: float | None = None,
                  categories: tuple[str, ...] | list[str] = LABELS) -> dict:
    """Return a checkpoint manifest (see the module doc)."""
    return {"architecture": architecture, "categories": list(categories),
            "input_size": list(input_size), "appearance_domain": appearance_domain,
            "val_miou": val_miou}


def save_checkpoint(path: str | Path, model: nn.Module, manifest: dict, **extra) -> None:
    """Write ``{"model", "manifest", **extra}`` to ``path`` atomically (tmp + rename)."""
    tmp = f"{path}.tmp"
    torch.save({"model": model.state_dict(), "manifest": manifest, **extra}, tmp)
    os.replace(tmp, path)


def check_manifest(manifest: dict, architecture: str,
                   categories: tuple[str, ...] | list[str] = LABELS) -> None:
    """Raise ``ValueError`` naming the manifest field that does not match."""
    if manifest.get("architecture") != architecture:
        raise ValueError(f"architecture={manifest.get('architecture')!r} in the checkpoint, "
                         f"expected {architecture!r}")
    if list(manifest.get("categories", ())) != list(categories):
        raise ValueError(f"categories={manifest.get('categories')!r} in the checkpoint, "
                         f"expected {list(categories)}")


def normalise(rgb: torch.Tensor) -> torch.Tensor:
    """Return (B, 3, H, W) float network input of (B, H, W, 3) uint8 frames."""
    x = rgb.permute(0, 3, 1, 2).float().div(255)
    mean = torch.tensor(MEAN, device=x.device).view(1, 3, 1, 1)
    return (x - mean) / torch.tensor(STD, device=x.device).view(1, 3, 1, 1)


class LearnedDetector(Detector):
    """Segmentation network from a checkpoint: rgb -> per-pixel argmax of 17 labels.

    Args:
        checkpoint: path of a checkpoint written by :func:`save_checkpoint` (see the
            module doc); its manifest must name ``architecture`` and :data:`LABELS`.
        architecture: one of :data:`ARCHITECTURES`.
        device: device the network is loaded onto (inputs must be on it).
        score_threshold: a pixel keeps its argmax label where that label's softmax
            probability is at least this, and is background otherwise (the per-pixel
            analogue of Mask R-CNN's and YOLO's detection score threshold); 0, the
            default, keeps every argmax.

    Examples:
        >>> import tempfile, os
        >>> net = build_network()
        >>> path = os.path.join(tempfile.mkdtemp(), "det.pt")
        >>> save_checkpoint(path, net, make_manifest("lraspp_mobilenet_v3_large", (120, 160), "A"))
        >>> LearnedDetector(path)(torch.zeros(1, 60, 80, 3, dtype=torch.uint8)).shape
        torch.Size([1, 60, 80])
    """

    in_keys = (keys.RGB,)

    def __init__(self, checkpoint: str | Path, architecture: str = "lraspp_mobilenet_v3_large",
                 device: str = "cpu", score_threshold: float = 0.0):
        super().__init__()
        if not 0.0 <= score_threshold <= 1.0:
            raise ValueError(f"score_threshold={score_threshold} must lie in [0, 1]")
        self.score_threshold = score_threshold
        ckpt = torch.load(checkpoint, map_location=device, weights_only=True)
        check_manifest(ckpt["manifest"], architecture)
        self.manifest = ckpt["manifest"]
        self.net = build_network(architecture).to(device)
        self.net.load_state_dict(ckpt["model"])
        self.net.eval()
        self.input_size = tuple(self.manifest["input_size"])

    def logits(self, rgb: torch.Tensor) -> torch.Tensor:
        """Return (B, 17, H, W) class scores of (B, H, W, 3) uint8 frames."""
        x = normalise(rgb)
        size = x.shape[-2:]
        if tuple(size) != self.input_size:
            x = F.interpolate(x, self.input_size, mode="bilinear", align_corners=False)
        out = self.net(x)["out"]
        if out.shape[-2:] != size:
            out = F.interpolate(out, size, mode="bilinear", align_corners=False)
        return out

    def forward(self, rgb: torch.Tensor) -> torch.Tensor:
        scores = self.logits(rgb)
        if self.score_threshold <= 0.0:
            return scores.argmax(1)
        prob, label = scores.softmax(1).max(1)
        return label.masked_fill(prob < self.score_threshold, BACKGROUND)
