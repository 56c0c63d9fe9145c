"""``SemanticMap``: depth + semantics + pose -> SemExp-style top-down semantic map.

Channels (``4 + 16``): obstacle, explored, current location, past locations, then the
15 categories and "other". Per frame, points 0.25-0.88 m above the floor mark
obstacles (>= 1 point per cell), any valid point marks the cell explored (>= 1) and a
category needs >= 5 points in a cell. Frames are accumulated (max) into a global map
of ``2 M`` cells centred on the agent's start; ``local_map`` is the M x M window,
re-centred on the agent every ``recentre_every`` steps (one goal step; ``local_map_origin``
is the world x, y of its cell (0, 0) corner, rows growing with y; ``global_map_origin``
that of the global map), ``explored_area`` the explored m^2 of the global map, and
``global_map`` is the global map's first four channels max-pooled 2x to M x M (the
"global 4" of the policy's standard input). Maps are uint8 0/1: a step writes a copy
of the window, and at B = 16, M = 240 a float32 copy alone costs 19 ms.

Each frame writes only the cells its points hit, into the global map, the window and
the pooled map at once (the window is gathered from the global map only when it
moves), so a step costs O(pixels), not O(map). Per-cell point counts for the
thresholds use a scratch buffer whose touched entries are zeroed after use.

Options: ``augment`` (``True`` or a :class:`~torchnav.perception.map_augment.MapAugment`)
switches on the augmentation pieces described in ``map_augment``; with ``stairs`` on,
``stair_map`` (M, M) is written as well. ``height_map=True`` keeps the max point height
above the floor per cell (points up to the band top; the floor reads 0) and writes
``height_map`` (2, M, M): window and pooled global, for the study's height-map
ablation. Neither costs anything when off. All per-env state lives in buffers and is
reset with a mask.

>>> from torchrl.envs import TransformedEnv, Compose
>>> from torchnav.sim.env import ObjectNavEnv
>>> from torchnav.sim.render_rgbd import RenderRGBD
>>> env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2),
...                      Compose(RenderRGBD(), SemanticMap(semantic_key="semantic_gt")))
>>> td = env.reset()
>>> td["local_map"].shape, td["global_map"].shape
(torch.Size([2, 20, 240, 240]), torch.Size([2, 4, 240, 240]))
"""

from __future__ import annotations

import math
from typing import NamedTuple

import torch
from tensordict import TensorDictBase
from torchrl.data import Binary, Bounded, Composite, Unbounded
from torchrl.envs.transforms import Transform

from torchnav import keys
from torchnav.categories import NUM_SEMANTIC_CHANNELS
from torchnav.perception.map_augment import (
    MapAugment,
    close_holes,
    remove_small_blobs,
    stair_points,
)
from torchnav.perception.projection import camera_points
from torchnav.reset_mask import reset_mask
from torchnav.sim.camera import Camera

NUM_MAP_CHANNELS = 4 + NUM_SEMANTIC_CHANNELS
OBSTACLE, EXPLORED, CURRENT, PAST = 0, 1, 2, 3
NUM_POOLED = 4
STAIRS = NUM_MAP_CHANNELS  # extra state channel when augment.stairs is on


class _Cells(NamedTuple):
    g: torch.Tensor  # flat index into the global map at channel 0, -1 outside
    l: torch.Tensor  # ... into the window
    p: torch.Tensor  # ... into the pooled map


class SemanticMap(Transform):
    """Batched semantic mapping (SemExp channels and thresholds); see the module doc."""

    def __init__(self, map_size: int = 240, resolution: float = 0.05, camera: Camera = Camera(),
                 semantic_key: str = keys.SEMANTIC,
                 obstacle_band: tuple[float, float] = (0.25, 0.88), category_threshold: int = 5,
                 recentre_every: int = 25, augment: bool | MapAugment = False,
                 height_map: bool = False):
        super().__init__(in_keys=[keys.DEPTH, semantic_key, keys.POSE],
                         out_keys=[keys.LOCAL_MAP, keys.GLOBAL_MAP])
        reach = math.ceil(camera.max_depth / resolution) + 2
        if map_size % 2 or map_size < 2 * reach:
            raise ValueError(f"map_size={map_size} must be even and >= {2 * reach} cells "
                             f"(twice the {camera.max_depth} m vision range at {resolution} m)")
        if not isinstance(augment, MapAugment):
            augment = MapAugment() if augment else MapAugment.off()
        self.m, self.res, self.camera = map_size, resolution, camera
        self.semantic_key = semantic_key
        self.aug = augment
        self.band = (obstacle_band[0], augment.band_top(obstacle_band[1]))
        self.cat_threshold = category_threshold
        self.recentre_every = recentre_every
        self.height = height_map
        self.channels = NUM_MAP_CHANNELS + int(augment.stairs)
        # half-width (cells) of the square holding every point of a frame: the image
        # corners reach max_depth * hypot(1, tan(hfov / 2)) sideways-and-ahead
        self.span = math.ceil(camera.max_depth * math.hypot(1.0, camera.width / 2 / camera.focal)
                              / resolution) + 2
        self._b = -1

    # ------------------------------------------------------------------ state
    def _state(self, b: int, device: torch.device) -> None:
        if self._b == b and self.glob.device == device:
            return
        self._b, m, c, g = b, self.m, self.channels, 2 * self.m
        u8 = dict(dtype=torch.uint8, device=device)
        # flat storages with one trailing "trash" slot: masked-out points write there
        self._g = torch.zeros(b * c * g * g + 1, **u8)
        self._l = torch.zeros(b * c * m * m + 1, **u8)
        self._p = torch.zeros(b * NUM_POOLED * m * m + 1, **u8)
        self.glob = self._g[:-1].view(b, c, g, g)
        self.local = self._l[:-1].view(b, c, m, m)
        self.pooled = self._p[:-1].view(b, NUM_POOLED, m, m)
        if self.height:
            self._hg = torch.zeros(b * g * g + 1, device=device)
            self._hl = torch.zeros(b * m * m + 1, device=device)
            self._hp = torch.zeros(b * m * m + 1, device=device)
        w = 2 * self.span
        self._counts = torch.zeros(b * (NUM_SEMANTIC_CHANNELS + 1) * w * w + 1,
                                   dtype=torch.int32, device=device)
        self.origin = torch.zeros(b, 2, device=device)  # world xy of global cell (0, 0)
        self.window = torch.zeros(b, 2, dtype=torch.long, device=device)  # row, col
        self.steps = torch.zeros(b, dtype=torch.long, device=device)
        self.here = torch.zeros(b, 2, dtype=torch.long, device=device)

    def _cell(self, xy: torch.Tensor) -> torch.Tensor:
        return torch.floor((xy - self.origin) / self.res).long().flip(-1)  # (row, col)

    # ------------------------------------------------------------------ writes
    def _cells(self, b: torch.Tensor, row: torch.Tensor, col: torch.Tensor) -> _Cells:
        """Return the flat channel-0 indices of cells (row, col) of envs ``b`` in the
        global map, the window and the pooled map (the trash slot where outside)."""
        m, g, c = self.m, 2 * self.m, self.channels
        in_g = (row >= 0) & (row < g) & (col >= 0) & (col < g)
        shape = (-1,) + (1,) * (row.dim() - 1)  # window offsets broadcast over points
        lr = row - self.window[:, 0].reshape(shape)
        lc = col - self.window[:, 1].reshape(shape)
        in_l = in_g & (lr >= 0) & (lr < m) & (lc >= 0) & (lc < m)
        return _Cells(torch.where(in_g, (b * c * g + row) * g + col, -1),
                      torch.where(in_l, (b * c * m + lr) * m + lc, -1),
                      torch.where(in_g, (b * NUM_POOLED * m + row // 2) * m + col // 2, -1))

    def _put(self, cells: _Cells, ch, ok: torch.Tensor, value: int, pool: bool = True) -> None:
        """Write ``value`` at channel ``ch`` of ``cells`` where ``ok``, in the global map,
        the window and (if ``pool``) the pooled map."""
        m, g = self.m, 2 * self.m
        v = torch.tensor(value, dtype=torch.uint8, device=ok.device)
        for flat, base, plane in ((self._g, cells.g, g * g), (self._l, cells.l, m * m),
                                  (self._p, cells.p, m * m))[:3 if pool else 2]:
            put = ok & (base >= 0)
            flat.index_put_((torch.where(put, base + ch * plane, flat.numel() - 1).view(-1),), v)

    def _repool(self, cells: _Cells, b: torch.Tensor, row: torch.Tensor, col: torch.Tensor,
                ok: torch.Tensor) -> None:
        """Recompute obstacle cells of the pooled map over ``cells`` from their 2x2
        children in the global map."""
        g, c = 2 * self.m, self.channels
        top = (b * c * g + row // 2 * 2) * g + col // 2 * 2
        kids = torch.stack([top, top + 1, top + g, top + g + 1])
        put = ok & (cells.p >= 0)
        val = self._g[torch.where(put, kids, 0)].amax(0)
        self._p[torch.where(put, cells.p, self._p.numel() - 1)] = val

    def _reach(self, key: torch.Tensor, ok: torch.Tensor, threshold: int) -> torch.Tensor:
        """Return ``ok`` & (number of ok points sharing ``key`` >= threshold)."""
        key = torch.where(ok, key, self._counts.numel() - 1)
        key = key.view(-1)
        self._counts.index_add_(0, key, torch.ones_like(key, dtype=torch.int32))
        hit = self._counts[key] >= threshold
        self._counts[key] = 0
        return ok & hit.view(ok.shape)

    def _heights(self, cells: _Cells, b: torch.Tensor, h: torch.Tensor, ok: torch.Tensor
                 ) -> None:
        """Raise the (one-channel) height planes over ``cells`` of envs ``b`` to ``h``."""
        m, g = self.m, 2 * self.m
        h = h.clamp_min(0.0)
        for flat, base, extra in ((self._hg, cells.g, (self.channels - 1) * g * g),
                                  (self._hl, cells.l, (self.channels - 1) * m * m),
                                  (self._hp, cells.p, (NUM_POOLED - 1) * m * m)):
            idx = torch.where(ok & (base >= 0), base - b * extra, flat.numel() - 1)
            flat.scatter_reduce_(0, idx.view(-1), h.reshape(-1), "amax")

    # ------------------------------------------------------------------ update
    def _frame(self, td: TensorDictBase) -> None:
        """Write one frame's observations into the maps."""
        depth, sem, pose = td[keys.DEPTH], td[self.semantic_key], td[keys.POSE]
        b, dev = pose.shape[0], pose.device
        pts, valid = camera_points(depth, pose, self.camera)
        pts, valid = pts.view(b, -1, 3), valid.view(b, -1)
        env = torch.arange(b, device=dev)[:, None]
        row = torch.floor((pts[..., 1] - self.origin[:, 1:]) / self.res).long()
        col = torch.floor((pts[..., 0] - self.origin[:, :1]) / self.res).long()
        h = pts[..., 2]
        here = self._cell(pose[:, :2])
        lo, top = self.band
        obstacle = valid & (h >= lo) & (h <= top)
        # per-cell counts: categories 0..15, then the floor (for clear_free)
        w, nk = 2 * self.span, NUM_SEMANTIC_CHANNELS + 1
        wr = (row - here[:, :1] + self.span).clamp(0, w - 1)
        wc = (col - here[:, 1:] + self.span).clamp(0, w - 1)
        cell = wr * w + wc
        cells = self._cells(env, row, col)
        label = sem.reshape(b, -1)
        is_cat = valid & (label >= 0) & (label < NUM_SEMANTIC_CHANNELS)
        cat = self._reach((env * nk + label.clamp(0, nk - 1)) * w * w + cell, is_cat,
                          self.cat_threshold)
        if self.aug.clear_free:
            floor = self._reach((env * nk + nk - 1) * w * w + cell, valid & (h < lo),
                                self.aug.free_points)
            self._put(cells, OBSTACLE, floor, 0)
        self._put(cells, OBSTACLE, obstacle, 1)
        if self.aug.clear_free:
            self._repool(cells, env, row, col, floor)
        self._put(cells, EXPLORED, valid, 1)
        self._put(cells, 4 + label.clamp(0, NUM_SEMANTIC_CHANNELS - 1), cat, 1, pool=False)
        if self.aug.stairs:
            dist = (pts[..., :2] - pose[:, None, :2]).norm(dim=-1)
            stepped, level = stair_points(h, dist, lo, self.aug)
            self._put(cells, STAIRS, valid & level, 0, pool=False)
            self._put(cells, STAIRS, valid & stepped, 1, pool=False)
        if self.height:
            self._heights(cells, env, h, valid & (h <= top))
        one = torch.ones(b, dtype=torch.bool, device=dev)
        envs = torch.arange(b, device=dev)
        self._put(self._cells(envs, self.here[:, 0], self.here[:, 1]), CURRENT, one, 0)
        now = self._cells(envs, here[:, 0], here[:, 1])
        self._put(now, CURRENT, one, 1)
        self._put(now, PAST, one, 1)
        self.here = here

    def _recentre(self, mask: torch.Tensor) -> None:
        """Move the window of the envs in ``mask`` onto the agent; refill it."""
        if not bool(mask.any()):
            return
        g, m = 2 * self.m, self.m
        start = (self.here - m // 2).clamp(0, g - m)
        self.window = torch.where(mask[:, None], start, self.window)
        envs = mask.nonzero()[:, 0]
        ar = torch.arange(m, device=mask.device)
        rows = (self.window[envs, 0, None] + ar)[:, :, None]
        cols = (self.window[envs, 1, None] + ar)[:, None, :]
        e = envs[:, None, None]
        self.local[envs] = self.glob[e[..., None], torch.arange(self.channels, device=mask.device)
                                     [None, :, None, None], rows[:, None], cols[:, None]]
        if self.height:
            hg = self._hg[:-1].view(-1, g, g)
            self._hl[:-1].view(-1, m, m)[envs] = hg[e, rows, cols]

    def _write(self, td: TensorDictBase) -> TensorDictBase:
        local = self.local[:, :NUM_MAP_CHANNELS].clone()
        if self.aug.remove_blobs:
            obst = remove_small_blobs(local[:, OBSTACLE] > 0, self.aug.min_blob_cells)
            local[:, OBSTACLE] = obst.to(torch.uint8)
        if self.aug.fill_holes:
            local[:, EXPLORED] = close_holes(local[:, EXPLORED] > 0, self.aug.hole_kernel).to(
                torch.uint8)
        td.set(keys.LOCAL_MAP, local)
        td.set(keys.MAP_ORIGIN, self.window_origin())
        td.set(keys.GLOBAL_MAP, self.pooled.clone())
        td.set(keys.GLOBAL_MAP_ORIGIN, self.origin.clone())
        explored = self.glob[:, EXPLORED].sum((1, 2), dtype=torch.float32)
        td.set(keys.EXPLORED_AREA, explored * self.res ** 2)
        if self.aug.stairs:
            td.set(keys.STAIR_MAP, self.local[:, STAIRS].clone())
        if self.height:
            b, m = self._b, self.m
            td.set(keys.HEIGHT_MAP, torch.stack([self._hl[:-1].view(b, m, m),
                                                 self._hp[:-1].view(b, m, m)], 1).clone())
        return td

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        self._frame(next_tensordict)
        self.steps += 1
        self._recentre(self.steps % self.recentre_every == 0)
        return self._write(next_tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        pose = tensordict_reset[keys.POSE]
        b = pose.shape[0]
        self._state(b, pose.device)
        self.clear(reset_mask(tensordict, tensordict_reset), pose[:, :2])
        self._frame(tensordict_reset)
        return self._write(tensordict_reset)

    def clear(self, mask: torch.Tensor, xy: torch.Tensor) -> None:
        """Start a fresh map, centred on ``xy`` (B, 2), for the envs in ``mask`` (B,)."""
        b = mask.shape[0]
        for flat in (self._g, self._l, self._p) + ((self._hg, self._hl, self._hp)
                                                   if self.height else ()):
            flat[:-1].view(b, -1)[mask] = 0
        centre = xy - self.m * self.res  # the agent sits in the global map's middle
        self.origin = torch.where(mask[:, None], centre, self.origin)
        self.steps = torch.where(mask, 0, self.steps)
        self.here = torch.where(mask[:, None], self._cell(xy), self.here)
        self._recentre(mask)

    def window_origin(self) -> torch.Tensor:
        """Return (B, 2) world x, y of the local window's cell (0, 0) corner."""
        return self.origin + self.window.flip(-1).float() * self.res

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        b, m, dev = observation_spec.shape, self.m, observation_spec.device
        u8 = dict(dtype=torch.uint8, device=dev)
        # Binary, not Bounded: a Bounded spec's per-element bounds cost ~30 ms per copy
        observation_spec[keys.LOCAL_MAP] = Binary(m, (*b, NUM_MAP_CHANNELS, m, m), **u8)
        observation_spec[keys.GLOBAL_MAP] = Binary(m, (*b, NUM_POOLED, m, m), **u8)
        observation_spec[keys.MAP_ORIGIN] = Unbounded((*b, 2), device=dev)
        observation_spec[keys.GLOBAL_MAP_ORIGIN] = Unbounded((*b, 2), device=dev)
        observation_spec[keys.EXPLORED_AREA] = Unbounded(b, device=dev)
        if self.aug.stairs:
            observation_spec[keys.STAIR_MAP] = Binary(m, (*b, m, m), **u8)
        if self.height:
            observation_spec[keys.HEIGHT_MAP] = Bounded(0.0, self.band[1], (*b, 2, m, m),
                                                        device=dev)
        return observation_spec
