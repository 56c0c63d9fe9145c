"""Depth to world points: the geometry of the semantic map (pure functions).

A pixel (u, v) with z-depth d sits ``d`` metres ahead of the camera, ``d * (u + 0.5 -
W/2) / f`` to its right and ``d * (H/2 - (v + 0.5)) / f`` above it (torchnav's camera
conventions). With the agent at (x, y, yaw) the point is at
``x + d (cos(yaw) + sin(yaw) du / f)``, ``y + d (sin(yaw) - cos(yaw) du / f)``, and at
height ``mount_height + d dv / f`` above the agent's floor: per env and column one
factor for each coordinate, so a frame costs one multiply-add per coordinate.

>>> import torch
>>> from torchnav.sim.camera import Camera
>>> cam = Camera(4, 2)
>>> depth = torch.full((1, 2, 4, 1), 2.0)
>>> pts, valid = camera_points(depth, torch.tensor([[0.0, 0.0, 0.0]]), cam)
>>> bool(valid.all()), round(float(pts[0, 0, 0, 0]), 3)
(True, 2.0)
>>> row, col, h, valid = cell_points(depth, torch.tensor([[0.0, 0.0, 0.0]]), cam,
...                                  torch.tensor([[-1.0, -1.0]]), 0.05)
>>> round(float(col[0, 0, 0]), 3), round(float(row[0, 0, 0]), 3) > 20
(60.0, True)
"""

from __future__ import annotations

import torch

from torchnav.sim.camera import Camera

FAR = 1e6  # metres: where invalid points are put by cell_points


def valid_depth(depth: torch.Tensor, camera: Camera) -> torch.Tensor:
    """Return the mask of usable depths (B, H, W) of ``depth`` (B, H, W, 1): zero, NaN,
    inf and clipped (min/max) depths are invalid."""
    d, eps = depth[..., 0], 1e-4
    return (d > camera.min_depth + eps) & (d < camera.max_depth - eps)


def _factors(pose: torch.Tensor, camera: Camera) -> tuple[torch.Tensor, torch.Tensor,
                                                            torch.Tensor]:
    """Return the (B, 1, W) x and y factors and the (1, H, 1) height factor of depth."""
    du = camera.column_offsets(pose.device)[None, None, :] / camera.focal
    dv = camera.row_offsets(pose.device)[None, :, None] / camera.focal
    c, s = torch.cos(pose[:, 2])[:, None, None], torch.sin(pose[:, 2])[:, None, None]
    return c + s * du, s - c * du, dv


def camera_points(depth: torch.Tensor, pose: torch.Tensor, camera: Camera
                  ) -> tuple[torch.Tensor, torch.Tensor]:
    """Return world points (B, H, W, 3) = (x, y, height above the agent's floor), zero
    where invalid, and the validity mask of :func:`valid_depth`."""
    d, valid = depth[..., 0], valid_depth(depth, camera)
    fx, fy, fh = _factors(pose, camera)
    pts = torch.stack([pose[:, 0, None, None] + d * fx, pose[:, 1, None, None] + d * fy,
                       camera.mount_height + d * fh], -1)
    return torch.where(valid[..., None], pts, torch.zeros_like(pts)), valid


def cell_points(depth: torch.Tensor, pose: torch.Tensor, camera: Camera,
                origin: torch.Tensor, resolution: float
                ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Return each pixel's fractional map row and column (y and x in cells from the map
    corner ``origin`` (B, 2)), its height above the floor (m) and the validity mask,
    all (B, H, W). Invalid pixels are put ``FAR`` metres away (off any map)."""
    valid = valid_depth(depth, camera)
    d = torch.where(valid, depth[..., 0], FAR)
    fx, fy, fh = _factors(pose, camera)
    off = (pose[:, :2] - origin) / resolution
    col = torch.addcmul(off[:, 0, None, None], d, fx / resolution)
    row = torch.addcmul(off[:, 1, None, None], d, fy / resolution)
    return row, col, torch.addcmul(torch.full_like(fh, camera.mount_height), d, fh), valid
