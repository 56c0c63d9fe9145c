"""Pinhole camera of the agent (Habitat ObjectNav defaults: 0.88 m, HFOV 79 deg, no tilt).

Pixel (u, v) has its centre at (u + 0.5, v + 0.5); the focal length in pixels is
``f = (W / 2) / tan(hfov / 2)`` for both axes (square pixels). A pixel's ray leaves
the camera at horizontal angle ``yaw - atan((u + 0.5 - W / 2) / f)`` and rises
``(H / 2 - (v + 0.5)) / hypot(f, u + 0.5 - W / 2)`` metres per metre of horizontal
travel. Depth is the distance along the optical axis (z-depth), as in Habitat.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class Camera:
    """Intrinsics and mounting of the RGB-D camera.

    Args:
        width: image width in pixels (even, >= 2).
        height: image height in pixels (even, >= 2).
        hfov_deg: horizontal field of view in degrees, in (0, 180).
        mount_height: height of the optical centre above the agent's floor, metres.
        min_depth: nearest depth in metres; nearer depths are clipped to it (or zeroed,
            see :class:`~torchnav.sim.renderer.RenderSettings`).
        max_depth: farthest depth in metres (the vision range); farther depths are
            clipped to it (or zeroed).

    Examples:
        >>> cam = Camera(width=160, height=120)
        >>> round(cam.focal, 3)
        97.048
        >>> cam.column_offsets()[:2].tolist()
        [-79.5, -78.5]
    """

    width: int = 160
    height: int = 120
    hfov_deg: float = 79.0
    mount_height: float = 0.88
    min_depth: float = 0.5
    max_depth: float = 5.0

    def __post_init__(self) -> None:
        if self.width < 2 or self.height < 2 or self.width % 2 or self.height % 2:
            raise ValueError(
                f"camera width={self.width}, height={self.height}: both must be even and >= 2"
            )
        if not 0.0 < self.hfov_deg < 180.0:
            raise ValueError(f"camera hfov_deg={self.hfov_deg} must lie in (0, 180)")
        if not 0.0 <= self.min_depth < self.max_depth:
            raise ValueError(
                f"camera min_depth={self.min_depth}, max_depth={self.max_depth}: "
                "need 0 <= min < max"
            )

    @property
    def focal(self) -> float:
        return (self.width / 2) / math.tan(math.radians(self.hfov_deg) / 2)

    def column_offsets(self, device=None, dtype=torch.float32) -> torch.Tensor:
        """Return (W,) horizontal pixel offsets ``u + 0.5 - W/2`` (right positive)."""
        return torch.arange(self.width, device=device, dtype=torch.float64).add(
            0.5 - self.width / 2).to(dtype)

    def row_offsets(self, device=None, dtype=torch.float32) -> torch.Tensor:
        """Return (H,) vertical pixel offsets ``H/2 - (v + 0.5)`` (up positive)."""
        return torch.arange(self.height, device=device, dtype=torch.float64).mul(-1).add(
            self.height / 2 - 0.5).to(dtype)
