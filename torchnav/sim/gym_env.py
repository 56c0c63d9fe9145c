"""Gymnasium view of the simulator: one env, registered as ``torchnav/ObjectNav-v0``.

Observation: ``rgb``, ``depth``, ``goal_category`` and ``pose``; actions 0-3 as in
:class:`ObjectNavEnv`. Reward: geodesic metres gained toward the success region at
this step, as :class:`ObjectNavEnv`'s own reward (a plain dense signal; torchnav's
reward transforms are the configurable ones). ``info`` carries distance_to_goal,
success, path_length and episode_id.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from tensordict import TensorDict

from torchnav import keys
from torchnav.categories import GOAL_CATEGORIES
from torchnav.sim.camera import Camera
from torchnav.sim.env import NUM_ACTIONS, ObjectNavEnv
from torchnav.sim.renderer import Renderer


class ObjectNavGymEnv(gym.Env):
    """Single-env gymnasium wrapper around :class:`ObjectNavEnv` and the renderer.

    Args:
        split: episode split of the underlying :class:`ObjectNavEnv`.
        camera: the camera rendered at every reset and step.
        render_mode: gymnasium render mode, ``"rgb_array"`` or None (``render()`` returns
            the last RGB frame either way).
        **env_kwargs: further :class:`ObjectNavEnv` arguments (``max_steps``, ``seed``,
            ...; not ``num_envs``, which is 1).

    Examples:
        >>> import gymnasium, torchnav
        >>> env = gymnasium.make("torchnav/ObjectNav-v0")
        >>> obs, info = env.reset(seed=0)
        >>> obs["rgb"].shape
        (120, 160, 3)
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, split: str = "val_mini", camera: Camera = Camera(),
                 render_mode: str | None = None, **env_kwargs):
        self.sim = ObjectNavEnv(split, num_envs=1, **env_kwargs)
        self.camera = camera
        self.renderer = Renderer(camera)
        self.render_mode = render_mode
        h, w = camera.height, camera.width
        self.observation_space = gym.spaces.Dict({
            keys.RGB: gym.spaces.Box(0, 255, (h, w, 3), np.uint8),
            keys.DEPTH: gym.spaces.Box(camera.min_depth, camera.max_depth, (h, w, 1),
                                       np.float32),
            keys.GOAL_CATEGORY: gym.spaces.Discrete(len(GOAL_CATEGORIES)),
            keys.POSE: gym.spaces.Box(-1e4, 1e4, (3,), np.float32),
        })
        self.action_space = gym.spaces.Discrete(NUM_ACTIONS)
        self._last_rgb: np.ndarray | None = None
        self._dist = 0.0

    def _obs(self, td) -> dict:
        pose, floor_z, storey = self.sim.camera_state()
        img = self.renderer(self.sim.scene_batch, pose, floor_z + self.camera.mount_height,
                            storey)
        self._last_rgb = img["rgb"][0].cpu().numpy()
        return {
            keys.RGB: self._last_rgb,
            keys.DEPTH: img["depth"][0].cpu().numpy().astype(np.float32),
            keys.GOAL_CATEGORY: int(td[keys.GOAL_CATEGORY][0]),
            keys.POSE: td[keys.POSE][0].cpu().numpy().astype(np.float32),
        }

    def _info(self, td) -> dict:
        ep = self.sim.episodes[0]
        return {
            "distance_to_goal": float(td[keys.DISTANCE_TO_GOAL][0]),
            "success": bool(td.get(keys.SUCCESS, torch.zeros(1, dtype=torch.bool))[0]),
            "path_length": float(td[keys.PATH_LENGTH][0]),
            "episode_id": ep.episode_id if ep else "",
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.sim.set_seed(seed)
        td = self.sim.reset()
        self._dist = float(td[keys.DISTANCE_TO_GOAL][0])
        return self._obs(td), self._info(td)

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"action={action!r} must be an integer in 0..3 "
                             "(0 stop, 1 forward, 2 left, 3 right)")
        td = self.sim.step(self._td(int(action)))["next"]
        dist = float(td[keys.DISTANCE_TO_GOAL][0])
        reward = self._dist - dist if np.isfinite(dist) and np.isfinite(self._dist) else 0.0
        self._dist = dist
        terminated = bool(td["terminated"][0])
        truncated = bool(td["truncated"][0]) and not terminated
        return self._obs(td), float(reward), terminated, truncated, self._info(td)

    def _td(self, action: int) -> TensorDict:
        return TensorDict({keys.ACTION: torch.tensor([action], device=self.sim.device)},
                          batch_size=[1], device=self.sim.device)

    def render(self):
        return self._last_rgb
