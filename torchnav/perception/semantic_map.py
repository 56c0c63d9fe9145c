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
"""

from __future__ import annotations

import math
from typing import NamedTuple

import torch
from tensordict import TensorDictBase
from torchrl.data import Binary, Bounded, Composite, Unbounded

from torchnav import keys
from torchnav.categories import NUM_SEMANTIC_CHANNELS
from torchnav.map_channels import (
    CURRENT,
    EXPLORED,
    NUM_MAP_CHANNELS,
    NUM_POOLED,
    OBSTACLE,
    PAST,
    category_channel,
)
from torchnav.perception.map_augment import (
    MapAugment,
    close_holes,
    remove_small_blobs,
    stair_points,
)
from torchnav.perception.projection import cell_points
from torchnav.perception.recycled_copies import RecycledCopies
from torchnav.reset_mask import reset_mask
from torchnav.sim.camera import Camera
from torchnav.stateful import StatefulTransform

STAIRS = NUM_MAP_CHANNELS  # extra state channel when augment.stairs is on
_HEIGHT_PLANES = ("height_global_flat", "height_window_flat", "height_pooled_flat")


class MapCells(NamedTuple):
    """Flat channel-0 indices of points in the padded global map, window and pooled map;
    a point off a map (or masked out) indexes a border cell, which is never read.

    Args:
        in_global: indices into the flat (B, C, 2M + 2, 2M + 2) global map.
        in_window: indices into the flat (B, C, M + 2, M + 2) local window.
        in_pooled: indices into the flat (B, 4, M + 2, M + 2) pooled global map.

    Examples:
        >>> cells = MapCells(torch.tensor([[45, 46, 47]]), torch.tensor([[13, 14, 15]]),
        ...                  torch.tensor([[7, 8, 9]]))  # (B, N) = (1, 3) points
        >>> cells.masked(torch.tensor([[True, False, True]])).in_global.tolist()  # 0: border
        [[45, 0, 47]]
        >>> cells.take(torch.tensor([2, 0])).in_window.tolist()  # flat point numbers
        [15, 13]
    """

    in_global: torch.Tensor
    in_window: torch.Tensor
    in_pooled: torch.Tensor

    def masked(self, ok: torch.Tensor) -> MapCells:
        """Return the indices with the points outside ``ok`` moved to a border cell."""
        return MapCells(self.in_global * ok, self.in_window * ok, self.in_pooled * ok)

    def take(self, points: torch.Tensor) -> MapCells:
        """Return the indices of the points numbered ``points`` (flat over the batch)."""
        return MapCells(*(t.reshape(-1)[points] for t in self))


class SemanticMap(StatefulTransform):
    """Batched semantic mapping (SemExp channels and thresholds); see the module doc.

    Args:
        map_size: M, the local window's side in cells (the global map has 2 M).
        resolution: metres per cell.
        camera: the camera whose depth frames are projected.
        semantic_key: the per-pixel category ids to map (``semantic`` from ``Detect``,
            or ``semantic_gt``).
        obstacle_band: heights (m above the floor) whose points mark obstacles.
        category_threshold: points of a category a cell needs to be marked with it.
        recentre_every: low-level steps between re-centrings of the window.
        augment: map augmentation (``True`` for the defaults of ``MapAugment``).
        height_map: also keep the max point height per cell (``height_map`` key).

    Per-env state (registered buffers, sized on the first reset; see
    :class:`~torchnav.stateful.StatefulTransform`): the padded flat maps
    ``global_flat`` (B, C, 2M + 2, 2M + 2), ``window_flat`` and ``pooled_flat`` (their
    unpadded views are ``glob``, ``local`` and ``pooled``), the height planes
    ``height_global_flat`` / ``height_window_flat`` / ``height_pooled_flat`` when
    ``height_map``, ``origin`` (B, 2) world x, y of global cell (0, 0), ``window``
    (B, 2) the window's (row, col) in the global map, ``steps`` (B,) steps since the
    map was started and ``here`` (B, 2) the agent's global cell at the last frame.

    A ``map_cleared`` (B,) bool in a step's tensordict (written by
    :class:`~torchnav.enhance.remapping_mask.RemappingMask` before this transform)
    starts a fresh map for those envs after the frame, centred on the agent.

    Examples:
        >>> from torchrl.envs import TransformedEnv, Compose
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> from torchnav.sim.render_rgbd import RenderRGBD
        >>> env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2),
        ...                      Compose(RenderRGBD(), SemanticMap(semantic_key="semantic_gt")))
        >>> td = env.reset()
        >>> td["local_map"].shape, td["global_map"].shape
        (torch.Size([2, 20, 240, 240]), torch.Size([2, 4, 240, 240]))
    """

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
        self._near_plane = (2 * self.span) ** 2
        for name in ("global_flat", "window_flat", "pooled_flat", "origin", "window", "steps",
                     "here") + (_HEIGHT_PLANES if height_map else ()):
            self.register_buffer(name, None)
        # the step's map copies, in memory reused once the step's consumers let go of them
        self._local_copies, self._pooled_copies = RecycledCopies(), RecycledCopies()
        # per-cell point counts around the agent (16 labels, then the floor): scratch,
        # all zero between frames, so neither saved nor restored
        self.register_buffer("_counts", None, persistent=False)

    # ------------------------------------------------------------------ state
    @property
    def batch_size(self) -> int:
        """Return the number of envs the state is sized for (0 before the first reset)."""
        return 0 if self.steps is None else self.steps.shape[0]

    def _state(self, b: int, device: torch.device) -> None:
        if self.batch_size == b and self.steps.device == device:
            return
        m, c, g = self.m, self.channels, 2 * self.m
        gp, mp = g + 2, m + 2  # one border cell around each map
        u8 = dict(dtype=torch.uint8, device=device)
        self.global_flat = torch.zeros(b * c * gp * gp, **u8)
        self.window_flat = torch.zeros(b * c * mp * mp, **u8)
        self.pooled_flat = torch.zeros(b * NUM_POOLED * mp * mp, **u8)
        if self.height:
            self.height_global_flat = torch.zeros(b * gp * gp, device=device)
            self.height_window_flat = torch.zeros(b * mp * mp, device=device)
            self.height_pooled_flat = torch.zeros(b * mp * mp, device=device)
        self.origin = torch.zeros(b, 2, device=device)
        self.window = torch.zeros(b, 2, dtype=torch.long, device=device)
        self.steps = torch.zeros(b, dtype=torch.long, device=device)
        self.here = torch.zeros(b, 2, dtype=torch.long, device=device)

    def _scratch_counts(self) -> torch.Tensor:
        b, device = self.batch_size, self.steps.device
        size = b * (NUM_SEMANTIC_CHANNELS + 1) * self._near_plane
        if self._counts is None or self._counts.numel() != size or self._counts.device != device:
            self._counts = torch.zeros(size, dtype=torch.int32, device=device)
        return self._counts

    @property
    def glob(self) -> torch.Tensor:
        """The (B, C, 2M, 2M) global maps (a view of ``global_flat``)."""
        gp = 2 * self.m + 2
        return self.global_flat.view(-1, self.channels, gp, gp)[..., 1:-1, 1:-1]

    @property
    def local(self) -> torch.Tensor:
        """The (B, C, M, M) local windows (a view of ``window_flat``)."""
        mp = self.m + 2
        return self.window_flat.view(-1, self.channels, mp, mp)[..., 1:-1, 1:-1]

    @property
    def pooled(self) -> torch.Tensor:
        """The (B, 4, M, M) pooled global maps (a view of ``pooled_flat``)."""
        mp = self.m + 2
        return self.pooled_flat.view(-1, NUM_POOLED, mp, mp)[..., 1:-1, 1:-1]

    def _map_bases(self) -> MapCells:
        """Return each env's offset (B, 1) in the three flat maps."""
        gp, mp = 2 * self.m + 2, self.m + 2
        env = torch.arange(self.batch_size, device=self.steps.device)[:, None]
        return MapCells(env * (self.channels * gp * gp), env * (self.channels * mp * mp),
                        env * (NUM_POOLED * mp * mp))

    def _cell(self, xy: torch.Tensor) -> torch.Tensor:
        return torch.floor((xy - self.origin) / self.res).long().flip(-1)  # (row, col)

    # ------------------------------------------------------------------ writes
    def _cells(self, row: torch.Tensor, col: torch.Tensor) -> MapCells:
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
        base = self._map_bases()
        return MapCells(*(f.long() + b.view(shape) for f, b in zip(flat, base, strict=True)))

    def _put(self, cells: MapCells, ch: int | torch.Tensor, value: int,
             ok: torch.Tensor | None = None, pool: bool = True) -> None:
        """Set channel ``ch`` (an int, or one per point) of ``cells`` to ``value`` (0 or 1)
        where ``ok`` (everywhere if None) in the global map, the window and (if ``pool``)
        the pooled map. A masked write is a max (min for 0) with the mask as a 0/1
        source, so points outside ``ok`` write what is already there."""
        m, g = self.m, 2 * self.m
        n = cells.in_global.numel()
        if ok is None:
            src = torch.full((n,), value, dtype=torch.uint8, device=cells.in_global.device)
        else:
            src = (ok if value else ~ok).reshape(-1).view(torch.uint8)
        maps = ((self.global_flat, cells.in_global, (g + 2) ** 2),
                (self.window_flat, cells.in_window, (m + 2) ** 2),
                (self.pooled_flat, cells.in_pooled, (m + 2) ** 2))
        for flat, idx, plane in maps[:3 if pool else 2]:
            if isinstance(ch, torch.Tensor):
                idx, ch_ = torch.add(idx, ch, alpha=plane), 0
            else:
                ch_ = ch
            if ok is None:
                flat[ch_ * plane:].put_(idx.reshape(-1), src)
            else:
                flat[ch_ * plane:].scatter_reduce_(0, idx.reshape(-1), src,
                                                   "amax" if value else "amin")

    def _repool(self, cells: MapCells) -> None:
        """Recompute the pooled obstacle cells at ``cells`` from their 2x2 children in the
        global map (the trash cell reads border cells)."""
        g, gp, mp = 2 * self.m, 2 * self.m + 2, self.m + 2
        env = cells.in_pooled // (NUM_POOLED * mp * mp)
        pos = cells.in_pooled % (NUM_POOLED * mp * mp)
        top = (env * (self.channels * gp) + (2 * (pos // mp) - 1).clamp(0, g)) * gp \
            + (2 * (pos % mp) - 1).clamp(0, g)
        glob = self.global_flat
        val = torch.maximum(glob[top].maximum(glob[top + 1]),
                            glob[top + gp].maximum(glob[top + gp + 1]))
        self.pooled_flat[cells.in_pooled] = val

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
        counts = self._scratch_counts()
        counts.index_add_(0, key, torch.ones_like(key, dtype=torch.int32))
        hit = counts[key] >= threshold
        counts[key] = 0
        return hit

    def _heights(self, cells: MapCells, h: torch.Tensor, ok: torch.Tensor) -> None:
        """Raise the (one-channel) height planes at ``cells`` to ``h`` where ``ok``."""
        h = h.clamp_min(0.0).view(-1)
        base = self._map_bases()
        for flat, idx, start, nch in (
                (self.height_global_flat, cells.in_global, base.in_global, self.channels),
                (self.height_window_flat, cells.in_window, base.in_window, self.channels),
                (self.height_pooled_flat, cells.in_pooled, base.in_pooled, NUM_POOLED)):
            flat.scatter_reduce_(0, ((idx - start + start // nch) * ok).view(-1), h, "amax")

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
        self._put(cells.take(cats), category_channel(cat), 1, hit, pool=False)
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
        more on CPU (index arithmetic per element instead of a strided memcpy); the
        windows' corners come to the host in one read, not one per env."""
        if not bool(mask.any()):
            return
        g, m = 2 * self.m, self.m
        start = (self.here - m // 2).clamp(0, g - m)
        self.window = torch.where(mask[:, None], start, self.window)
        hg = self.height_global_flat.view(-1, g + 2, g + 2)[:, 1:-1, 1:-1] if self.height else None
        hl = self.height_window_flat.view(-1, m + 2, m + 2)[:, 1:-1, 1:-1] if self.height else None
        glob, local = self.glob, self.local
        moved = mask.nonzero()[:, 0]
        for e, (r, c) in zip(moved.tolist(), self.window[moved].tolist(), strict=True):
            local[e].copy_(glob[e, :, r:r + m, c:c + m])
            if self.height:
                hl[e].copy_(hg[e, r:r + m, c:c + m])

    def _write(self, td: TensorDictBase) -> TensorDictBase:
        local = self._local_copies.copy(self.local[:, :NUM_MAP_CHANNELS])
        if self.aug.remove_blobs:
            obst = remove_small_blobs(local[:, OBSTACLE].bool(), self.aug.min_blob_cells)
            local[:, OBSTACLE] = obst.to(torch.uint8)
        if self.aug.fill_holes:
            local[:, EXPLORED] = close_holes(local[:, EXPLORED].bool(), self.aug.hole_kernel).to(
                torch.uint8)
        td.set(keys.LOCAL_MAP, local)
        td.set(keys.MAP_ORIGIN, self.window_origin())
        td.set(keys.GLOBAL_MAP, self._pooled_copies.copy(self.pooled))
        td.set(keys.GLOBAL_MAP_ORIGIN, self.origin.clone())
        # row sums in int16 (0/1 cells: <= 2M a row), then int32: 10x faster than one int32
        # sum, whose cast of the whole plane pays page faults on a fresh temporary
        explored = self.glob[:, EXPLORED].sum(2, dtype=torch.int16).sum(1, dtype=torch.int32)
        td.set(keys.EXPLORED_AREA, explored.float() * self.res ** 2)
        if self.aug.stairs:
            td.set(keys.STAIR_MAP, self.local[:, STAIRS].clone())
        if self.height:
            b, m = self.batch_size, self.m
            planes = [h.view(b, m + 2, m + 2)[:, 1:-1, 1:-1]
                      for h in (self.height_window_flat, self.height_pooled_flat)]
            td.set(keys.HEIGHT_MAP, torch.stack(planes, 1))
        return td

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        self._frame(next_tensordict)
        self.steps += 1
        self._recentre(self.steps % self.recentre_every == 0)
        cleared = next_tensordict.get(keys.MAP_CLEARED, None)
        if cleared is not None and bool(cleared.any()):
            self.clear(cleared.reshape(-1), next_tensordict[keys.POSE][:, :2])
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
        envs = mask.nonzero()[:, 0]  # index_fill_: a masked fill costs 100x more on the CPU
        for name in ("global_flat", "window_flat", "pooled_flat") + (
                _HEIGHT_PLANES if self.height else ()):
            getattr(self, name).view(b, -1).index_fill_(0, envs, 0)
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
