"""Colour tables for pictures: one colour per semantic id, per room type.

>>> semantic_colors().shape
(17, 3)
"""

from __future__ import annotations

import numpy as np

from torchnav.categories import BACKGROUND

_SEMANTIC = [
    (230, 25, 75), (60, 180, 75), (255, 225, 25), (0, 130, 200), (245, 130, 48),
    (145, 30, 180), (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 212),
    (0, 128, 128), (220, 190, 255), (170, 110, 40), (255, 250, 200), (128, 0, 0),
    (128, 128, 128), (40, 40, 40),
]
ROOM_COLORS = {
    "living room": (250, 235, 215), "bedroom": (225, 235, 250), "kitchen": (235, 250, 225),
    "dining room": (250, 250, 210), "bathroom": (215, 245, 245), "hallway": (240, 240, 240),
    "closet": (235, 225, 245), "stairwell": (245, 225, 225),
}


def semantic_colors() -> np.ndarray:
    """Return (17, 3) uint8 RGB colours indexed by semantic id (BACKGROUND last)."""
    out = np.array(_SEMANTIC, dtype=np.uint8)
    assert out.shape[0] == BACKGROUND + 1
    return out


def colorize_semantic(sem: np.ndarray) -> np.ndarray:
    """Return an RGB image of a (H, W) semantic id map."""
    return semantic_colors()[np.clip(sem, 0, BACKGROUND)]


def colorize_depth(depth: np.ndarray, max_depth: float = 5.0) -> np.ndarray:
    """Return an RGB image of a depth map (near bright, far dark; 0 black)."""
    d = np.clip(np.asarray(depth).squeeze(-1) / max_depth, 0, 1)
    v = (255 * (1 - d)).astype(np.uint8)
    v[np.asarray(depth).squeeze(-1) <= 0] = 0
    return np.stack([v, v, v], -1)
