"""``EpisodeVideo``: record one env's first episode as frames, map and planned path.

A pass-through transform for the low-level chain (after ``LocalPlanner``): every step
it draws env ``env_index``'s RGB and semantic frames beside its map, with the
planner's goal cells (magenta) and the path it currently plans (red: steepest descent
on the planner's distance field from the agent), until that episode ends. It reads
only tensordict keys: the plan comes from ``plan_goal_cells`` and ``plan_field``,
which ``LocalPlanner(expose_plan=True)`` writes (without them the map is drawn bare).
``write`` saves the video (mp4, or GIF where OpenCV cannot encode mp4).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.stateful import StatefulTransform
from torchnav.viz.map_picture import frames_and_map, write_video

_STEPS = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))


def planned_path(field: np.ndarray, start: tuple[int, int], max_cells: int = 2000
                 ) -> list[tuple[int, int]]:
    """Return the cells of the steepest descent on ``field`` (M, M) from ``start``."""
    m = field.shape[0]
    path = [start]
    r, c = start
    while len(path) < max_cells and np.isfinite(field[r, c]) and field[r, c] > 0:
        nxt = min(((r + dr, c + dc) for dr, dc in _STEPS
                   if 0 <= r + dr < m and 0 <= c + dc < m), key=lambda rc: field[rc])
        if field[nxt] >= field[r, c]:
            break
        r, c = nxt
        path.append(nxt)
    return path


class EpisodeVideo(StatefulTransform):
    """Frames of one env's first episode with map, goal and planned path.

    Args:
        env_index: the env whose first episode is recorded.
        semantic_key: the per-pixel category ids drawn beside the RGB frame.
        resolution: metres per map cell (to place the agent on the map).

    Its state is the list ``frames`` of (H, W, 3) uint8 pictures and whether it is
    still ``recording``; ``state_dict`` holds both (as extra state).

    Examples:
        >>> from torchrl.envs import TransformedEnv, Compose
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> from torchnav.sim.render_rgbd import RenderRGBD
        >>> from torchnav.perception.semantic_map import SemanticMap
        >>> from torchnav.nav.local_planner import LocalPlanner
        >>> video = EpisodeVideo(semantic_key="semantic_gt")
        >>> env = TransformedEnv(ObjectNavEnv("val_mini"), Compose(
        ...     RenderRGBD(), SemanticMap(semantic_key="semantic_gt"),
        ...     LocalPlanner(expose_plan=True), video))
        >>> td = env.reset()
        >>> td = env.step(td.set("goal_world", td["pose"][:, :2] + 2.0))
        >>> len(video.frames), video.frames[0].ndim
        (2, 3)
    """

    def __init__(self, env_index: int = 0, semantic_key: str = keys.SEMANTIC,
                 resolution: float = 0.05):
        super().__init__(in_keys=[], out_keys=[])
        self.i, self.semantic_key, self.res = env_index, semantic_key, resolution
        self.frames: list[np.ndarray] = []
        self.recording = True

    def clone(self) -> EpisodeVideo:
        twin = super().clone()
        twin.frames = list(self.frames)
        return twin

    def get_extra_state(self) -> dict:
        return {"frames": [torch.from_numpy(f) for f in self.frames],
                "recording": self.recording}

    def set_extra_state(self, state: dict) -> None:
        self.frames = [f.numpy() for f in state["frames"]]
        self.recording = state["recording"]

    def _draw(self, td: TensorDictBase) -> None:
        i = self.i
        local = td[keys.LOCAL_MAP][i].cpu()
        picture = frames_and_map(td[keys.RGB][i].cpu().numpy(),
                                 td[self.semantic_key][i].cpu().numpy(), local)
        if keys.PLAN_FIELD in td:
            m = local.shape[-1]
            h = picture.shape[0]
            scale = max(1, (h // 2 * 2) // m) if h >= m else 1
            x0 = picture.shape[1] - m * scale
            overlay = np.zeros((m, m), np.uint8)
            overlay[td[keys.PLAN_GOAL_CELLS][i].cpu().numpy()] = 1
            origin = td[keys.MAP_ORIGIN][i].cpu()
            here = torch.floor((td[keys.POSE][i, :2].cpu() - origin) / self.res)
            start = (int(here[1].clamp(0, m - 1)), int(here[0].clamp(0, m - 1)))
            for r, c in planned_path(td[keys.PLAN_FIELD][i].cpu().numpy(), start):
                overlay[r, c] = 2
            big = np.flipud(overlay).repeat(scale, 0).repeat(scale, 1)
            region = picture[: m * scale, x0: x0 + m * scale]
            region[big == 1] = (255, 0, 255)
            region[big == 2] = (230, 30, 30)
        self.frames.append(picture)

    def _call(self, next_td: TensorDictBase) -> TensorDictBase:
        if self.recording:
            self._draw(next_td)
            self.recording = not bool(next_td["done"].reshape(-1)[self.i])
        return next_td

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        if self.recording and not self.frames:
            self._draw(tensordict_reset)
        return tensordict_reset

    def write(self, path: str | Path, fps: int = 8) -> Path:
        """Write the recorded frames; return the file written."""
        if not self.frames:
            raise ValueError("EpisodeVideo: no frames recorded")
        return write_video(path, self.frames, fps)
