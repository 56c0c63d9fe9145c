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
moves), so a step costs O(pixels), not O(map). Each map has a one-cell border that
nothing reads: points off a map, invalid or masked out are clamped or sent there, so
a write needs no bounds test. Per-cell point counts for the thresholds use a scratch
buffer around the agent whose touched entries are zeroed after use.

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
from torchnav.perception.projection import cell_points
from torchnav.reset_mask import reset_mask
from torchnav.sim.camera import Camera

NUM_MAP_CHANNELS = 4 + NUM_SEMANTIC_CHANNELS
OBSTACLE, EXPLORED, CURRENT, PAST = 0, 1, 2, 3
NUM_POOLED = 4
STAIRS = NUM_MAP_CHANNELS  # extra state channel when augment.stairs is on


class _Cells(NamedTuple):
    """Flat channel-0 indices of points in the padded global map, window and pooled map;
    a point off a map (or masked out) indexes a border cell, which is never read."""

    g: torch.Tensor
    l: torch.Tensor
    p: torch.Tensor

    def masked(self, ok: torch.Tensor) -> _Cells:
        """Return the indices with the points outside ``ok`` moved to a border cell."""
        return _Cells(self.g * ok, self.l * ok, self.p * ok)

    def take(self, points: torch.Tensor) -> _Cells:
        """Return the indices of the points numbered ``points`` (flat over the batch)."""
        return _Cells(*(t.reshape(-1)[points] for t in self))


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
        gp, mp = g + 2, m + 2  # one border cell around each map
        u8 = dict(dtype=torch.uint8, device=device)
        self._g = torch.zeros(b * c * gp * gp, **u8)
        self._l = torch.zeros(b * c * mp * mp, **u8)
        self._p = torch.zeros(b * NUM_POOLED * mp * mp, **u8)
        self.glob = self._g.view(b, c, gp, gp)[..., 1:-1, 1:-1]
        self.local = self._l.view(b, c, mp, mp)[..., 1:-1, 1:-1]
        self.pooled = self._p.view(b, NUM_POOLED, mp, mp)[..., 1:-1, 1:-1]
        self._env = env = torch.arange(b, device=device)[:, None]
        self._base = _Cells(env * (c * gp * gp), env * (c * mp * mp),
                            env * (NUM_POOLED * mp * mp))
        if self.height:
            self._hg = torch.zeros(b * gp * gp, device=device)
            self._hl = torch.zeros(b * mp * mp, device=device)
            self._hp = torch.zeros(b * mp * mp, device=device)
        w = 2 * self.span
        # per-cell point counts around the agent: 16 labels, then the floor
        self._near_plane = w * w
        self._counts = torch.zeros(b * (NUM_SEMANTIC_CHANNELS + 1) * w * w, dtype=torch.int32,
                                   device=device)
        self.origin = torch.zeros(b, 2, device=device)  # world xy of global cell (0, 0)
        self.window = torch.zeros(b, 2, dtype=torch.long, device=device)  # row, col
        self.steps = torch.zeros(b, dtype=torch.long, device=device)
        self.here = torch.zeros(b, 2, dtype=torch.long, device=device)

    def _cell(self, xy: torch.Tensor) -> torch.Tensor:
        return torch.floor((xy - self.origin) / self.res).long().flip(-1)  # (row, col)

    # ------------------------------------------------------------------ writes
    def _cells(self, row: torch.Tensor, col: torch.Tensor) -> _Cells:
        """Return the indices of global cells (``row``, ``col``) (B, ...) in the three maps;
        fractional cells are floored, cells off a map land on its border."""
        m, g = self.m, 2 * self.m
        shape = (-1,) + (1,) * (row.dim() - 1)
        row = (row + 1).clamp_(0, g + 1).floor_()  # padded rows: the border is 0 and g + 1
        col = (col + 1).clamp_(0, g + 1).floor_()
        wr, wc = (self.window + 0.0).unbind(-1)
        lr = (row - wr.view(shape)).clamp_(0, m + 1)
        lc = (col - wc.view(shape)).clamp_(0, m + 1)
        pr, pc = (row + 1).mul_(0.5).floor_(), (col + 1).mul_(0.5).floor_()
        flat = (torch.add(col, row, alpha=g + 2), torch.add(lc, lr, alpha=m + 2),
                torch.add(pc, pr, alpha=m + 2))
        base = self._base
        return _Cells(*(f.long() + b.view(shape) for f, b in zip(flat, base, strict=True)))

    def _put(self, cells: _Cells, ch: int | torch.Tensor, value: int,
             ok: torch.Tensor | None = None, pool: bool = True) -> None:
        """Set channel ``ch`` (an int, or one per point) of ``cells`` to ``value`` (0 or 1)
        where ``ok`` (everywhere if None) in the global map, the window and (if ``pool``)
        the pooled map. A masked write is a max (min for 0) with the mask as a 0/1
        source, so points outside ``ok`` write what is already there."""
        m, g = self.m, 2 * self.m
        n = cells.g.numel()
        if ok is None:
            src = torch.full((n,), value, dtype=torch.uint8, device=cells.g.device)
        else:
            src = (ok if value else ~ok).reshape(-1).view(torch.uint8)
        for flat, idx, plane in ((self._g, cells.g, (g + 2) ** 2), (self._l, cells.l, (m + 2) ** 2),
                                 (self._p, cells.p, (m + 2) ** 2))[:3 if pool else 2]:
            if isinstance(ch, torch.Tensor):
                idx, ch_ = torch.add(idx, ch, alpha=plane), 0
            else:
                ch_ = ch
            if ok is None:
                flat[ch_ * plane:].put_(idx.reshape(-1), src)
            else:
                flat[ch_ * plane:].scatter_reduce_(0, idx.reshape(-1), src,
                                                   "amax" if value else "amin")

    def _repool(self, cells: _Cells) -> None:
        """Recompute the pooled obstacle cells at ``cells`` from their 2x2 children in the
        global map (the trash cell reads border cells)."""
        g, gp, mp = 2 * self.m, 2 * self.m + 2, self.m + 2
        env, pos = cells.p // (NUM_POOLED * mp * mp), cells.p % (NUM_POOLED * mp * mp)
        top = (env * (self.channels * gp) + (2 * (pos // mp) - 1).clamp(0, g)) * gp \
            + (2 * (pos % mp) - 1).clamp(0, g)
        val = torch.maximum(self._g[top].maximum(self._g[top + 1]),
                            self._g[top + gp].maximum(self._g[top + gp + 1]))
        self._p[cells.p] = val

    def _near(self, points: torch.Tensor, row: torch.Tensor, col: torch.Tensor,
              here: torch.Tensor) -> torch.Tensor:
        """Return the count-buffer keys (label plane 0) of the points numbered ``points``
        (flat over the batch) of fractional global cells ``row``, ``col`` (B, N): their
        cell in a square of ``2 span`` cells centred on the agent's cell ``here``."""
        w, n = 2 * self.span, row.shape[1]
        env = points // n
        corner = (here[env] - self.span).float()
        wr = (row.view(-1)[points] - corner[:, 0]).clamp_(0, w - 1).floor_()
        wc = (col.view(-1)[points] - corner[:, 1]).clamp_(0, w - 1).floor_()
        return torch.add(wc, wr, alpha=w).long() + env * ((NUM_SEMANTIC_CHANNELS + 1) * w * w)

    def _reach(self, key: torch.Tensor, threshold: int) -> torch.Tensor:
        """Return, per point, whether at least ``threshold`` points share its ``key``."""
        self._counts.index_add_(0, key, torch.ones_like(key, dtype=torch.int32))
        hit = self._counts[key] >= threshold
        self._counts[key] = 0
        return hit

    def _heights(self, cells: _Cells, h: torch.Tensor, ok: torch.Tensor) -> None:
        """Raise the (one-channel) height planes at ``cells`` to ``h`` where ``ok``."""
        h = h.clamp_min(0.0).view(-1)
        for flat, idx, base, nch in ((self._hg, cells.g, self._base.g, self.channels),
                                     (self._hl, cells.l, self._base.l, self.channels),
                                     (self._hp, cells.p, self._base.p, NUM_POOLED)):
            flat.scatter_reduce_(0, ((idx - base + base // nch) * ok).view(-1), h, "amax")

    # ------------------------------------------------------------------ update
    def _frame(self, td: TensorDictBase) -> None:
        """Write one frame's observations into the maps."""
        depth, sem, pose = td[keys.DEPTH], td[self.semantic_key], td[keys.POSE]
        b = pose.shape[0]
        row, col, h, valid = (t.view(b, -1) for t in
                              cell_points(depth, pose, self.camera, self.origin, self.res))
        here = self._cell(pose[:, :2])
        cells = self._cells(row, col)  # invalid points are FAR: on the border
        lo, top = self.band
        label = sem.reshape(b, -1)
        cats = (valid & (label >= 0) & (label < NUM_SEMANTIC_CHANNELS)).view(-1).nonzero()[:, 0]
        cat = label.view(-1)[cats]
        hit = self._reach(self._near(cats, row, col, here) + cat * self._near_plane,
                          self.cat_threshold)
        if self.aug.clear_free:
            free = (valid & (h < lo)).view(-1).nonzero()[:, 0]
            seen = self._reach(self._near(free, row, col, here)
                               + NUM_SEMANTIC_CHANNELS * self._near_plane, self.aug.free_points)
            self._put(cells.take(free), OBSTACLE, 0, seen)
        self._put(cells, OBSTACLE, 1, (h >= lo) & (h <= top))
        if self.aug.clear_free:
            self._repool(cells.take(free).masked(seen))
        self._put(cells, EXPLORED, 1)
        self._put(cells.take(cats), 4 + cat, 1, hit, pool=False)
        if self.aug.stairs:
            dx = (col - (pose[:, :1] - self.origin[:, :1]) / self.res)
            dist = torch.hypot(dx, row - (pose[:, 1:2] - self.origin[:, 1:]) / self.res) * self.res
            stepped, level = stair_points(h, dist, lo, self.aug)
            self._put(cells, STAIRS, 0, valid & level, pool=False)
            self._put(cells, STAIRS, 1, valid & stepped, pool=False)
        if self.height:
            self._heights(cells, h, valid & (h <= top))
        self._put(self._cells(self.here[:, :1] + 0.0, self.here[:, 1:] + 0.0), CURRENT, 0)
        now = self._cells(here[:, :1] + 0.0, here[:, 1:] + 0.0)
        self._put(now, CURRENT, 1)
        self._put(now, PAST, 1)
        self.here = here

    def _recentre(self, mask: torch.Tensor) -> None:
        """Move the window of the envs in ``mask`` onto the agent; refill it.

        One slice copy per moved env: a batched gather of the windows costs 30-70x
        more on CPU (index arithmetic per element instead of a strided memcpy)."""
        if not bool(mask.any()):
            return
        g, m = 2 * self.m, self.m
        start = (self.here - m // 2).clamp(0, g - m)
        self.window = torch.where(mask[:, None], start, self.window)
        hg = self._hg.view(-1, g + 2, g + 2)[:, 1:-1, 1:-1] if self.height else None
        hl = self._hl.view(-1, m + 2, m + 2)[:, 1:-1, 1:-1] if self.height else None
        for e in mask.nonzero()[:, 0].tolist():
            r, c = self.window[e].tolist()
            self.local[e].copy_(self.glob[e, :, r:r + m, c:c + m])
            if self.height:
                hl[e].copy_(hg[e, r:r + m, c:c + m])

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
        explored = self.glob[:, EXPLORED].sum((1, 2), dtype=torch.int32).float()  # 2x faster
        td.set(keys.EXPLORED_AREA, explored * self.res ** 2)
        if self.aug.stairs:
            td.set(keys.STAIR_MAP, self.local[:, STAIRS].clone())
        if self.height:
            b, m = self._b, self.m
            planes = [h.view(b, m + 2, m + 2)[:, 1:-1, 1:-1] for h in (self._hl, self._hp)]
            td.set(keys.HEIGHT_MAP, torch.stack(planes, 1))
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
            flat.view(b, -1)[mask] = 0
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
