"""``SemanticMap``: depth + semantics + pose -> SemExp-style top-down semantic map.

Channels (``4 + 16``): obstacle, explored, current location, past locations, then the
15 categories and "other". Per frame, points 0.25-0.88 m above the floor mark
obstacles (>= 1 point per cell), any valid point marks the cell explored (>= 1) and a
category needs >= 5 points in a cell. Frames are accumulated (max) into a global map
of ``2 M`` cells centred on the agent's start; ``local_map`` is the M x M window,
re-centred on the agent every ``recentre_every`` steps (one goal step); ``local_map_origin``
is the world (x, y) of its cell (0, 0) corner (rows grow with y, columns with x). All per-env
state lives in buffers and is reset with a mask. Map augmentation is not part of
this module yet.

>>> from torchrl.envs import TransformedEnv, Compose
>>> from torchnav.sim.env import ObjectNavEnv
>>> from torchnav.sim.render_rgbd import RenderRGBD
>>> env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2),
...                      Compose(RenderRGBD(), SemanticMap(semantic_key="semantic_gt")))
>>> env.reset()["local_map"].shape
torch.Size([2, 20, 240, 240])
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite, Unbounded
from torchrl.envs.transforms import Transform

from torchnav import keys
from torchnav.categories import NUM_SEMANTIC_CHANNELS
from torchnav.perception.projection import camera_points, cell_counts
from torchnav.sim.camera import Camera

LOCAL_MAP = keys.LOCAL_MAP
NUM_MAP_CHANNELS = 4 + NUM_SEMANTIC_CHANNELS
OBSTACLE, EXPLORED, CURRENT, PAST = 0, 1, 2, 3


class SemanticMap(Transform):
    """Batched semantic mapping (SemExp channels and thresholds); see the module doc."""

    def __init__(self, map_size: int = 240, resolution: float = 0.05, camera: Camera = Camera(),
                 semantic_key: str = "semantic",
                 obstacle_band: tuple[float, float] = (0.25, 0.88), category_threshold: int = 5,
                 recentre_every: int = 25):
        super().__init__(in_keys=[keys.DEPTH, semantic_key, keys.POSE], out_keys=[LOCAL_MAP])
        reach = math.ceil(camera.max_depth / resolution) + 2
        if map_size % 2 or map_size < 2 * reach:
            raise ValueError(f"map_size={map_size} must be even and >= {2 * reach} cells "
                             f"(twice the {camera.max_depth} m vision range at {resolution} m)")
        self.m, self.res, self.camera = map_size, resolution, camera
        self.semantic_key = semantic_key
        self.band, self.cat_threshold = obstacle_band, category_threshold
        self.recentre_every = recentre_every
        self.reach = reach
        self.global_map: torch.Tensor | None = None

    def _state(self, b: int, device) -> None:
        g = 2 * self.m
        if self.global_map is None or self.global_map.shape[0] != b:
            self.global_map = torch.zeros(b, NUM_MAP_CHANNELS, g, g, device=device)
            self.origin = torch.zeros(b, 2, device=device)  # world xy of global cell (0, 0)
            self.window = torch.zeros(b, 2, dtype=torch.long, device=device)  # row, col
            self.steps = torch.zeros(b, dtype=torch.long, device=device)

    def _cell(self, xy: torch.Tensor) -> torch.Tensor:
        return torch.floor((xy - self.origin) / self.res).long().flip(-1)  # (row, col)

    def _recentre(self, mask: torch.Tensor, xy: torch.Tensor) -> None:
        g, half = 2 * self.m, self.m // 2
        start = (self._cell(xy) - half).clamp(0, g - self.m)
        self.window = torch.where(mask[:, None], start, self.window)

    def _update(self, td: TensorDictBase) -> TensorDictBase:
        depth, sem, pose = td[keys.DEPTH], td[self.semantic_key], td[keys.POSE]
        b, dev = pose.shape[0], pose.device
        g, r = 2 * self.m, self.reach
        pts, valid = camera_points(depth, pose, self.camera)
        here = self._cell(pose[:, :2])
        win_origin = self.origin + (here.flip(-1) - r).float() * self.res
        h = pts[..., 2]
        band = (h >= self.band[0]) & (h <= self.band[1])
        occ = cell_counts(pts, valid, (~band).long(), win_origin, 2 * r, self.res, 2)
        cats = cell_counts(pts, valid, sem, win_origin, 2 * r, self.res,
                           NUM_SEMANTIC_CHANNELS)
        frame = torch.zeros(b, NUM_MAP_CHANNELS, 2 * r, 2 * r, device=dev)
        frame[:, OBSTACLE] = (occ[:, 0] >= 1).float()
        frame[:, EXPLORED] = (occ.sum(1) >= 1).float()
        frame[:, 4:] = (cats >= self.cat_threshold).float()
        rows = (here[:, 0, None] - r + torch.arange(2 * r, device=dev))[:, :, None]
        cols = (here[:, 1, None] - r + torch.arange(2 * r, device=dev))[:, None, :]
        inside = (rows >= 0) & (rows < g) & (cols >= 0) & (cols < g)
        flat = (rows.clamp(0, g - 1) * g + cols.clamp(0, g - 1)).view(b, 1, -1)
        vals = (frame * inside[:, None]).view(b, NUM_MAP_CHANNELS, -1)
        gm = self.global_map.view(b, NUM_MAP_CHANNELS, -1)
        gm.scatter_reduce_(2, flat.expand(-1, NUM_MAP_CHANNELS, -1), vals, "amax")
        gm[:, CURRENT] = 0.0
        spot = (here[:, 0].clamp(0, g - 1) * g + here[:, 1].clamp(0, g - 1))[:, None]
        gm[:, CURRENT].scatter_(1, spot, 1.0)
        gm[:, PAST].scatter_(1, spot, 1.0)
        self.steps += 1
        self._recentre(self.steps % self.recentre_every == 0, pose[:, :2])
        wr = (self.window[:, 0, None] + torch.arange(self.m, device=dev))[:, :, None]
        wc = (self.window[:, 1, None] + torch.arange(self.m, device=dev))[:, None, :]
        idx = (wr * g + wc).view(b, 1, -1).expand(-1, NUM_MAP_CHANNELS, -1)
        td.set(LOCAL_MAP, gm.gather(2, idx).view(b, NUM_MAP_CHANNELS, self.m, self.m))
        return td.set(keys.MAP_ORIGIN, self.window_origin())

    def window_origin(self) -> torch.Tensor:
        """Return (B, 2) world x, y of the local window's cell (0, 0) corner."""
        return self.origin + self.window.flip(-1).float() * self.res

    def clear(self, mask: torch.Tensor, xy: torch.Tensor) -> None:
        """Start a fresh map, centred on ``xy`` (B, 2), for the envs in ``mask`` (B,)."""
        self.global_map[mask] = 0.0
        centre = xy - self.m * self.res  # the agent sits in the global map's middle
        self.origin = torch.where(mask[:, None], centre, self.origin)
        self.steps = torch.where(mask, 0, self.steps)
        self._recentre(mask, xy)

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        return self._update(next_tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        pose = tensordict_reset[keys.POSE]
        b = pose.shape[0]
        self._state(b, pose.device)
        mask = torch.ones(b, dtype=torch.bool, device=pose.device)
        if tensordict is not None and "_reset" in tensordict:
            mask = tensordict["_reset"].reshape(b)
        self.clear(mask, pose[:, :2])
        return self._update(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        b = observation_spec.shape
        observation_spec[LOCAL_MAP] = Bounded(0.0, 1.0, (*b, NUM_MAP_CHANNELS, self.m, self.m),
                                              device=observation_spec.device)
        observation_spec[keys.MAP_ORIGIN] = Unbounded((*b, 2), device=observation_spec.device)
        return observation_spec
