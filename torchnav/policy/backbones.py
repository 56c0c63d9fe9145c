"""Map feature extractors for the policy: ResNet-18, ViT (torchvision) and SemExp's CNN.

``backbone(name, in_channels, image_size)`` returns the module and its feature width:

* ``resnet18``: torchvision's ResNet-18 with its first convolution taking
  ``in_channels`` and no classifier (512 features after global pooling);
* ``vit``: torchvision's ``VisionTransformer``, ViT-Base by default (12 layers, 12
  heads, width 768), with the map cut into ``patches_per_side`` ^ 2 patches (4 x 4 = 16,
  the study's setting) and the [CLS] token's output as the feature;
* ``semexp``: SemExp's global-policy CNN (:class:`SemExpCNN`).

``load_backbone_weights`` reads a local state dict (say torchvision's ImageNet
``resnet18`` or ``vit_b_16`` file) into a backbone: classifier entries are dropped, a
first convolution over another channel count is rebuilt from the mean over the file's
input channels, and a ViT's patch kernel and position embeddings are resized
(bilinear) to the patch grid in use. Nothing is downloaded.

>>> import torch
>>> net, width = backbone("resnet18", in_channels=24, image_size=120)
>>> net(torch.zeros(2, 24, 120, 120)).shape, width
(torch.Size([2, 512]), 512)
"""

from __future__ import annotations

from pathlib import Path

import torch
import torch.nn.functional as F
from torch import nn
from torchvision.models import VisionTransformer, resnet18

from torchnav.policy.semexp_cnn import SemExpCNN

NETWORKS = ("resnet18", "vit", "semexp")


def _resnet18(in_channels: int) -> tuple[nn.Module, int]:
    net = resnet18(weights=None)
    if in_channels != 3:
        net.conv1 = nn.Conv2d(in_channels, 64, 7, 2, 3, bias=False)
    net.fc = nn.Identity()
    return net, 512


def _vit(in_channels: int, image_size: int, patches_per_side: int, layers: int, heads: int,
         width: int, mlp: int) -> tuple[nn.Module, int]:
    if image_size % patches_per_side:
        raise ValueError(f"image_size={image_size}: the ViT cuts the map into "
                         f"{patches_per_side} x {patches_per_side} patches, so the map side "
                         f"must be a multiple of patches_per_side={patches_per_side}")
    p = image_size // patches_per_side
    net = VisionTransformer(image_size, p, layers, heads, width, mlp)
    if in_channels != 3:
        net.conv_proj = nn.Conv2d(in_channels, width, p, p)
    net.heads = nn.Identity()
    return net, width


def backbone(name: str, in_channels: int, image_size: int, patches_per_side: int = 4,
             vit_layers: int = 12, vit_heads: int = 12, vit_width: int = 768,
             vit_mlp: int = 3072) -> tuple[nn.Module, int]:
    """Return (module, feature width) of backbone ``name`` (one of :data:`NETWORKS`).

    Args:
        name: ``"resnet18"``, ``"vit"`` or ``"semexp"``.
        in_channels: channels of the input map.
        image_size: side of the (square) input map, pixels.
        patches_per_side: ViT only: the map is cut into ``patches_per_side`` ^ 2 patches
            (must divide ``image_size``).
        vit_layers: ViT only: transformer layers.
        vit_heads: ViT only: attention heads.
        vit_width: ViT only: token width (the feature width).
        vit_mlp: ViT only: hidden width of the MLP blocks.
    """
    if name not in NETWORKS:
        raise ValueError(f"network={name!r} is unknown; allowed: {list(NETWORKS)}")
    if name == "resnet18":
        return _resnet18(in_channels)
    if name == "vit":
        return _vit(in_channels, image_size, patches_per_side, vit_layers, vit_heads,
                    vit_width, vit_mlp)
    net = SemExpCNN(in_channels, image_size)
    return net, net.width


def _first_conv(weight: torch.Tensor, channels: int) -> torch.Tensor:
    """Return ``weight`` (O, I, k, k) rebuilt for ``channels`` inputs (mean, rescaled)."""
    if weight.shape[1] == channels:
        return weight
    mean = weight.mean(1, keepdim=True)
    return mean.repeat(1, channels, 1, 1) * (weight.shape[1] / channels)


def _resized(state: dict, target: dict, conv: str) -> dict:
    """Adapt a ViT file's patch kernel and position embeddings to ``target``'s shapes."""
    w = state[conv + ".weight"]
    k = target[conv + ".weight"].shape[-1]
    if w.shape[-1] != k:  # keep the response to a constant patch: scale by the area ratio
        state[conv + ".weight"] = F.interpolate(w, size=(k, k), mode="bilinear",
                                                align_corners=False) * (w.shape[-1] / k) ** 2
    key = "encoder.pos_embedding"
    pos, want = state[key], target[key].shape[1] - 1
    if pos.shape[1] - 1 != want:
        side, new = round((pos.shape[1] - 1) ** 0.5), round(want ** 0.5)
        grid = pos[:, 1:].reshape(1, side, side, -1).permute(0, 3, 1, 2)
        grid = F.interpolate(grid, size=(new, new), mode="bilinear", align_corners=False)
        state[key] = torch.cat([pos[:, :1], grid.permute(0, 2, 3, 1).reshape(1, want, -1)], 1)
    return state


def load_backbone_weights(net: nn.Module, path: str | Path) -> None:
    """Load the local state dict at ``path`` into backbone ``net`` (see the module doc)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"backbone weights={str(path)!r}: no such file (weights are "
                                "never downloaded; give a local state dict)")
    state = torch.load(path, map_location="cpu", weights_only=True)
    for wrapper in ("state_dict", "model"):
        if isinstance(state, dict) and isinstance(state.get(wrapper), dict):
            state = state[wrapper]
    state = {k: v for k, v in state.items() if not k.startswith(("fc.", "heads."))}
    target = net.state_dict()
    conv = "conv1" if hasattr(net, "conv1") else "conv_proj"
    if conv + ".weight" not in state:
        raise ValueError(f"backbone weights={str(path)!r} hold no {conv}.weight: not a "
                         f"{type(net).__name__} state dict")
    state[conv + ".weight"] = _first_conv(state[conv + ".weight"],
                                          target[conv + ".weight"].shape[1])
    if isinstance(net, VisionTransformer):
        state = _resized(state, target, conv)
    bad = [k for k, v in state.items() if k in target and v.shape != target[k].shape]
    if bad:
        raise ValueError(f"backbone weights={str(path)!r}: shapes differ for {bad[:3]}")
    net.load_state_dict(state, strict=True)
