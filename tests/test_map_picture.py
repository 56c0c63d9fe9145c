"""Map pictures: known cells get known colours; the episode video is written and readable."""

import cv2
import numpy as np
import torch

from torchnav.colors import semantic_colors
from torchnav.perception.map_rgb import PALETTE
from torchnav.viz.map_picture import frames_and_map, map_image, write_video


def test_known_cells_get_known_colours():
    local = torch.zeros(20, 6, 6, dtype=torch.uint8)
    local[1, :3] = 1  # explored rows 0..2
    local[0, 0, 0] = 1  # obstacle
    local[4 + 3, 1, 1] = 1  # bed
    local[2, 2, 2] = 1  # agent
    img = map_image(local)[::-1]  # back to row 0 = south
    assert tuple(img[0, 0]) == tuple(PALETTE[2].tolist())
    assert tuple(img[1, 1]) == tuple(semantic_colors()[3])
    assert tuple(img[2, 2]) == (255, 0, 0)
    assert tuple(img[0, 1]) == tuple(PALETTE[1].tolist()) and tuple(img[5, 5]) == (255,) * 3
    assert map_image(local, scale=3).shape == (18, 18, 3)


def test_frames_and_map_and_video(tmp_path):
    local = torch.zeros(20, 30, 30, dtype=torch.uint8)
    frames = []
    for t in range(5):
        local[1, :, : 5 * t + 5] = 1
        frames.append(frames_and_map(np.zeros((30, 40, 3), np.uint8),
                                     np.full((30, 40), 16), local))
    out = write_video(tmp_path / "ep.mp4", frames, fps=4)
    assert out.exists() and out.stat().st_size > 0
    cap = cv2.VideoCapture(str(out))
    ok, first = cap.read()
    assert ok and first.shape[:2] == frames[0].shape[:2]
    cap.release()
