"""Pictures of a house and an episode: top-down plan beside a strip of frames.

>>> from torchnav.sim.scene_store import SceneStore
>>> data = SceneStore().scene("tn2-s000003-f1-A")
>>> topdown(data.house, data.grid, storey=0).dtype
dtype('uint8')
"""

from __future__ import annotations

import cv2
import numpy as np

from torchnav.categories import CATEGORIES, NUM_CATEGORIES
from torchnav.colors import ROOM_COLORS, colorize_depth, colorize_semantic, semantic_colors
from torchnav.sim.geodesic import instance_mask
from torchnav.sim.occupancy import NavGrid
from torchnav.sim.scene import House


def topdown(house: House, grid: NavGrid, storey: int = 0, region: np.ndarray | None = None,
            path: np.ndarray | None = None, start: tuple[float, float, float] | None = None,
            scale: int = 2) -> np.ndarray:
    """Return an RGB top-down image (north up) of one storey.

    Rooms are tinted by type, walls dark, furniture grey, objects of the 15 categories
    in their colours; ``region`` (Gy, Gx) is drawn in green, ``path`` (N, 2) world
    points as a line and ``start`` (x, y, yaw) as an arrow.
    """
    gy, gx = grid.shape
    img = np.full((gy, gx, 3), 255, np.uint8)
    res, (ox, oy) = grid.resolution, grid.origin
    for room in house.rooms:
        if room.storey != storey:
            continue
        x0, y0, x1, y1 = room.rect
        c0, r0 = int((x0 - ox) / res), int((y0 - oy) / res)
        c1, r1 = int((x1 - ox) / res), int((y1 - oy) / res)
        img[r0:r1, c0:c1] = ROOM_COLORS.get(room.kind, (230, 230, 230))
    img[~grid.navigable[storey] & ~np.isnan(grid.height[storey])] = (205, 205, 205)
    img[grid.occupied[storey]] = (150, 150, 150)
    colors = semantic_colors()
    for obj in house.objects:
        if obj.storey == storey and obj.semantic < NUM_CATEGORIES:
            img[instance_mask(grid, obj.instance_id)] = colors[obj.semantic]
    img[grid.structure[storey]] = (40, 40, 40)
    if region is not None:
        img[region] = (0.5 * img[region] + 0.5 * np.array([40, 200, 40])).astype(np.uint8)
    img = np.ascontiguousarray(np.flipud(img).repeat(scale, 0).repeat(scale, 1))

    def px(x, y):
        return int((x - ox) / res * scale), int((gy - (y - oy) / res) * scale)

    if path is not None and len(path) > 1:
        pts = np.array([px(x, y) for x, y in path], np.int32)
        cv2.polylines(img, [pts], False, (220, 30, 30), max(1, scale), cv2.LINE_AA)
    if start is not None:
        x, y, yaw = start
        p0 = px(x, y)
        p1 = px(x + 0.6 * np.cos(yaw), y + 0.6 * np.sin(yaw))
        cv2.arrowedLine(img, p0, p1, (0, 0, 255), max(2, scale), tipLength=0.4)
        cv2.circle(img, p0, 4 * scale, (0, 0, 255), -1)
    for room in house.rooms:
        if room.storey == storey:
            x0, y0, x1, y1 = room.rect
            cv2.putText(img, room.kind, px(x0 + 0.2, (y0 + y1) / 2), cv2.FONT_HERSHEY_SIMPLEX,
                        0.35 * scale / 2, (60, 60, 60), 1, cv2.LINE_AA)
    return img


def legend(height: int) -> np.ndarray:
    """Return an RGB legend of the 15 category colours, ``height`` pixels tall."""
    img = np.full((height, 150, 3), 255, np.uint8)
    colors = semantic_colors()
    for i, name in enumerate(CATEGORIES):
        y = 14 + i * 16
        if y > height - 4:
            break
        cv2.rectangle(img, (6, y - 10), (18, y + 2), tuple(int(c) for c in colors[i]), -1)
        cv2.putText(img, name, (24, y), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1,
                    cv2.LINE_AA)
    return img


def frame_strip(rgbs: list[np.ndarray], depths: list[np.ndarray], sems: list[np.ndarray],
                max_depth: float = 5.0) -> np.ndarray:
    """Return rows of RGB, depth and semantic frames side by side (one column per frame)."""
    cols = [np.concatenate([r, colorize_depth(d, max_depth), colorize_semantic(s)], 0)
            for r, d, s in zip(rgbs, depths, sems, strict=True)]
    pad = np.full((cols[0].shape[0], 4, 3), 255, np.uint8)
    out = []
    for c in cols:
        out += [c, pad]
    return np.concatenate(out[:-1], 1)


def side_by_side(left: np.ndarray, right: np.ndarray, gap: int = 8) -> np.ndarray:
    """Return two RGB images next to each other, top-aligned on a white canvas."""
    h = max(left.shape[0], right.shape[0])
    canvas = np.full((h, left.shape[1] + gap + right.shape[1], 3), 255, np.uint8)
    canvas[: left.shape[0], : left.shape[1]] = left
    canvas[: right.shape[0], left.shape[1] + gap:] = right
    return canvas


def save_png(path, rgb: np.ndarray) -> None:
    """Write an RGB image as PNG (OpenCV wants BGR)."""
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {path}")
