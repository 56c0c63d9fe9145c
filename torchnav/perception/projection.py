"""Depth to world points: the geometry of the semantic map (a pure function).

A pixel (u, v) with z-depth d sits ``d`` metres ahead of the camera, ``d * (u + 0.5 -
W/2) / f`` to its right and ``d * (H/2 - (v + 0.5)) / f`` above it (torchnav's camera
conventions). With the agent at (x, y, yaw) the point is at
``x + d cos(yaw) + r sin(yaw)``, ``y + d sin(yaw) - r cos(yaw)``, and at height
``mount_height + up`` above the agent's floor.

>>> import torch
>>> from torchnav.sim.camera import Camera
>>> cam = Camera(4, 2)
>>> depth = torch.full((1, 2, 4, 1), 2.0)
>>> pts, valid = camera_points(depth, torch.tensor([[0.0, 0.0, 0.0]]), cam)
>>> bool(valid.all()), round(float(pts[0, 0, 0, 0]), 3)
(True, 2.0)
"""

from __future__ import annotations

import torch

from torchnav.sim.camera import Camera


def camera_points(depth: torch.Tensor, pose: torch.Tensor, camera: Camera
                  ) -> tuple[torch.Tensor, torch.Tensor]:
    """Return world points (B, H, W, 3) = (x, y, height above the agent's floor) and a
    validity mask; zero, NaN, inf and clipped (min/max) depths are invalid."""
    d = depth[..., 0]
    f = camera.focal
    du = camera.column_offsets(depth.device)[None, None, :]
    dv = camera.row_offsets(depth.device)[None, :, None]
    right, up = d * du / f, d * dv / f
    c, s = torch.cos(pose[:, 2])[:, None, None], torch.sin(pose[:, 2])[:, None, None]
    x = pose[:, 0, None, None] + d * c + right * s
    y = pose[:, 1, None, None] + d * s - right * c
    h = camera.mount_height + up
    eps = 1e-4
    valid = torch.isfinite(d) & (d > camera.min_depth + eps) & (d < camera.max_depth - eps)
    pts = torch.stack([x, y, h], -1)
    return torch.where(valid[..., None], pts, torch.zeros_like(pts)), valid

