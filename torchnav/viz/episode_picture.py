"""Picture of one oracle episode: top-down plan, path and a strip of frames.

>>> img = episode_picture("val_mini", 0, width=160, frames=2)
>>> img.ndim, img.dtype
(3, dtype('uint8'))
"""

from __future__ import annotations

import cv2
import numpy as np
import torch
from torchrl.envs import TransformedEnv

from torchnav import keys
from torchnav.nav.oracle import GeodesicOracle
from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.render_rgbd import RenderRGBD
from torchnav.viz.house_picture import frame_strip, legend, side_by_side, topdown


def episode_picture(split: str, episode: int, width: int = 320, frames: int = 6) -> np.ndarray:
    """Return the RGB picture of one oracle episode of a split."""
    src = EpisodeSource(split)
    src.start_at(episode)
    base = ObjectNavEnv(split, num_envs=1, source=src)
    env = TransformedEnv(base, RenderRGBD(Camera(width, width * 3 // 4)))
    oracle = GeodesicOracle(base)
    td = env.reset()
    ep = base.episodes[0]
    shots, path = [td.clone()], [base.pose_true[0, :2].clone()]
    while True:
        td = env.step(oracle(td))["next"]
        shots.append(td.clone())
        path.append(base.pose_true[0, :2].clone())
        if bool(td["done"].any()):
            break
    pick = np.linspace(0, len(shots) - 1, frames).round().astype(int)
    strip = frame_strip([shots[i][keys.RGB][0].numpy() for i in pick],
                        [shots[i][keys.DEPTH][0].numpy() for i in pick],
                        [shots[i][keys.SEMANTIC_GT][0].numpy() for i in pick])
    data = base.store.scene(ep.scene_id)
    field = base.store.goal_field(ep.scene_id, ep.goal, ep.floor_id)
    plan = topdown(data.house, data.grid, ep.floor_id, region=field[ep.floor_id] <= 0,
                   path=torch.stack(path).numpy(), start=(*ep.start_position[:2], ep.start_yaw))
    right = np.concatenate([strip, np.full((10, strip.shape[1], 3), 255, np.uint8),
                            _caption(strip.shape[1], ep, td)], 0)
    return side_by_side(side_by_side(plan, legend(plan.shape[0])), right)


def _caption(width: int, ep, td) -> np.ndarray:
    img = np.full((60, width, 3), 255, np.uint8)
    text = (f"{ep.scene_id}  episode {ep.episode_id}: find {ep.object_category}  "
            f"D={ep.geodesic_distance:.2f} m  steps={int(td[keys.EPISODE_STEPS][0])}  "
            f"success={bool(td[keys.SUCCESS][0])}")
    cv2.putText(img, text, (4, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "rows: RGB, depth (near = bright), semantic ground truth", (4, 46),
                cv2.FONT_HERSHEY_SIMPLEX, 0.45, (80, 80, 80), 1, cv2.LINE_AA)
    return img
