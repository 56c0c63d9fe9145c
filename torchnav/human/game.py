"""One teleoperated episode: the agent's env and camera, stepped by a person's actions.

A :class:`HumanEpisode` runs a one-env :class:`ObjectNavEnv` with :class:`RenderRGBD`
on a single episode, so the person sees exactly the agent's observations (egocentric
RGB and depth at the configured resolution, the goal category, the step count) and
nothing else. Every step appends to the trajectory (action, geodesic distance to the
success region, path length, pose, collision, time); the observation says whether the
last move was blocked, so the page can show it. :meth:`HumanEpisode.record` is the
finished episode's JSON record and :meth:`HumanEpisode.episode_record` the
:class:`EpisodeRecord` the agents' metric code scores.
"""

from __future__ import annotations

import base64
import math
import time

import cv2
import numpy as np
import torch
from torchrl.envs import TransformedEnv

from torchnav import keys
from torchnav.eval.runner import EpisodeRecord
from torchnav.sim.camera import Camera
from torchnav.sim.env import NUM_ACTIONS, ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.episodes import Episode
from torchnav.sim.render_rgbd import RenderRGBD
from torchnav.sim.scene_store import SceneStore

__all__ = ["FORWARD_M", "SUCCESS_M", "TURN_DEG", "HumanEpisode", "png_data_url"]

FORWARD_M, TURN_DEG = 0.25, 30.0  # the agents' step sizes (ObjectNavEnv's defaults)
SUCCESS_M = 1.0  # success: stop within this geodesic distance of a goal object


def png_data_url(image: np.ndarray) -> str:
    """PNG data URL of an (H, W, 3) RGB or (H, W) grey uint8 image.

    >>> png_data_url(np.zeros((2, 2), np.uint8))[:30]
    'data:image/png;base64,iVBORw0K'
    """
    if image.ndim == 3:
        image = image[..., ::-1]  # OpenCV writes BGR
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(image))
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return "data:image/png;base64," + base64.b64encode(buf.tobytes()).decode("ascii")


class HumanEpisode:
    """A single episode played one action at a time (see the module doc).

    Args:
        episode: the episode to play.
        index: its index in its split (``-1`` for a sampled practice episode).
        key: its key in the participant's records (``e<index>`` or ``p<k>``).
        store: scene cache shared between episodes.
        camera: the agent's camera (resolution, HFOV, depth range).
        max_steps: the agents' step limit; the episode ends there.
        split: split name, kept in the record.

    Examples:
        >>> from torchnav.sim.episodes import load_split
        >>> from torchnav.sim.env import FORWARD, STOP
        >>> game = HumanEpisode(load_split("val_mini").episodes[0], index=0, key="e0")
        >>> obs = game.observation()
        >>> obs["goal"], obs["step"], obs["width"], obs["rgb"][:22]
        ('toilet', 0, 160, 'data:image/png;base64,')
        >>> game.step(FORWARD); game.step(STOP); game.done, len(game.actions)
        (True, 2)
    """

    def __init__(self, episode: Episode, index: int, key: str, store: SceneStore | None = None,
                 camera: Camera = Camera(), max_steps: int = 500, split: str = "val"):
        store = store or SceneStore()
        source = EpisodeSource(split, store, episodes=[episode], sample=False)
        base = ObjectNavEnv(num_envs=1, max_steps=max_steps, source=source, store=store,
                            forward_step=FORWARD_M, turn_angle_deg=TURN_DEG)
        self.env = TransformedEnv(base, RenderRGBD(camera))
        self.episode, self.index, self.key, self.split = episode, index, key, split
        self.camera, self.max_steps = camera, max_steps
        self.td = self.env.reset()
        self.started = time.time()
        self.actions: list[int] = []
        self.times: list[float] = []
        self.collided: list[bool] = []
        self.distance = [float(self.td[keys.DISTANCE_TO_GOAL][0])]
        self.path = [float(self.td[keys.PATH_LENGTH][0])]
        self.poses = [self._pose()]
        self.done = False
        self.success = False
        self.stopped = False
        self.wrong_floor = False

    def _pose(self) -> list[float]:
        x, y, yaw = self.env.base_env.pose_true[0].tolist()
        return [round(x, 4), round(y, 4), round(yaw, 5)]

    @property
    def steps(self) -> int:
        """Actions taken so far (stop included)."""
        return len(self.actions)

    def step(self, action: int) -> None:
        """Apply one action (0 stop, 1 forward, 2 left, 3 right) to a running episode."""
        if self.done:
            raise ValueError(f"episode {self.key} has ended")
        if isinstance(action, bool) or not isinstance(action, int) or not \
                0 <= action < NUM_ACTIONS:
            raise ValueError(f"action={action!r}: must be an int in 0..3")
        self.td.set(keys.ACTION, torch.tensor([action]))
        nxt = self.env.step(self.td)["next"]
        self.td = nxt
        self.actions.append(action)
        self.times.append(round(time.time() - self.started, 3))
        self.collided.append(bool(nxt[keys.COLLIDED][0]))
        self.distance.append(float(nxt[keys.DISTANCE_TO_GOAL][0]))
        self.path.append(float(nxt[keys.PATH_LENGTH][0]))
        self.poses.append(self._pose())
        if bool(nxt["done"][0]):
            self.done = True
            self.success = bool(nxt[keys.SUCCESS][0])
            self.stopped = bool(nxt["terminated"][0])
            self.wrong_floor = int(nxt[keys.STOREY][0]) != self.episode.floor_id

    def observation(self) -> dict:
        """What the person sees: RGB and depth PNGs, goal category, step count and whether
        the last move was blocked (``collided``; ``collisions`` counts them)."""
        rgb = self.td[keys.RGB][0].numpy()
        depth = self.td[keys.DEPTH][0, ..., 0].numpy()
        grey = np.clip(depth / self.camera.max_depth * 255.0, 0, 255).astype(np.uint8)
        return {"episode": self.key, "goal": self.episode.object_category, "step": self.steps,
                "max_steps": self.max_steps, "width": self.camera.width,
                "height": self.camera.height, "rgb": png_data_url(rgb),
                "depth": png_data_url(grey), "min_depth": self.camera.min_depth,
                "max_depth": self.camera.max_depth, "done": self.done,
                "collided": bool(self.collided and self.collided[-1]),
                "collisions": sum(self.collided)}

    def episode_record(self) -> EpisodeRecord:
        """The trajectory as the agents' :class:`EpisodeRecord` (for the metric code)."""
        return EpisodeRecord(
            self.index, self.episode.episode_id, self.episode.scene_id,
            self.episode.object_category, self.episode.geodesic_distance, self.success,
            torch.tensor(self.distance), torch.tensor(self.path), stopped=self.stopped,
            wrong_floor=self.wrong_floor)

    def record(self) -> dict:
        """JSON record of the trajectory (finished or not)."""
        ep = self.episode
        finite = [d if math.isfinite(d) else None for d in self.distance]
        return {"key": self.key, "split": self.split, "episode_index": self.index,
                "episode_id": ep.episode_id, "scene_id": ep.scene_id,
                "category": ep.object_category, "floor_id": ep.floor_id,
                "geodesic_distance": ep.geodesic_distance, "max_steps": self.max_steps,
                "width": self.camera.width, "height": self.camera.height,
                "steps": self.steps, "success": self.success, "stopped": self.stopped,
                "wrong_floor": self.wrong_floor, "actions": self.actions,
                "distance": finite, "path_length": self.path, "poses": self.poses,
                "collided": self.collided, "times_s": self.times,
                "started_at": self.started}
