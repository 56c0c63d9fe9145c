"""Pictures of the semantic map: map to colour image, frames beside the map, videos.

Map colours are those of the compressed map (``torchnav.perception.map_rgb``; the
category colours of ``torchnav.colors``), drawn north up.

>>> import torch
>>> local = torch.zeros(20, 4, 4, dtype=torch.uint8); local[1] = 1; local[0, 0, 0] = 1
>>> img = map_image(local)
>>> img.shape, img[3, 0].tolist()  # row 0 (south) is drawn at the bottom
((4, 4, 3), [96, 96, 96])
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import torch
from PIL import Image

from torchnav.colors import colorize_semantic
from torchnav.perception.map_rgb import encode_map_rgb
from torchnav.viz.house_picture import side_by_side


def map_image(local: torch.Tensor, scale: int = 1) -> np.ndarray:
    """Return the (M*scale, M*scale, 3) uint8 RGB picture of one (K, M, M) map, north up."""
    rgb = encode_map_rgb(local[None].cpu())[0].permute(1, 2, 0).numpy()
    return np.ascontiguousarray(np.flipud(rgb).repeat(scale, 0).repeat(scale, 1))


def frames_and_map(rgb: np.ndarray, semantic: np.ndarray, local: torch.Tensor) -> np.ndarray:
    """Return the RGB frame above its semantic labels, beside the map (one env)."""
    frames = np.concatenate([rgb, colorize_semantic(semantic)], 0)
    m = local.shape[-1]
    scale = max(1, frames.shape[0] // m)
    return side_by_side(frames, map_image(local, scale))


def write_video(path: str | Path, frames: list[np.ndarray], fps: int = 8) -> Path:
    """Write RGB frames as an mp4 (OpenCV ``mp4v``); fall back to a GIF next to it if
    OpenCV cannot encode mp4. Return the path written."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
    if writer.isOpened():
        for f in frames:
            writer.write(cv2.cvtColor(np.ascontiguousarray(f), cv2.COLOR_RGB2BGR))
        writer.release()
        return path
    gif = path.with_suffix(".gif")
    images = [Image.fromarray(f) for f in frames]
    images[0].save(gif, save_all=True, append_images=images[1:], duration=1000 // fps, loop=0)
    return gif
