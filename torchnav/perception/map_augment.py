"""Map augmentation of FSE, L3MVN and NaviFormer, as pure functions and one config.

:class:`MapAugment` switches each piece on its own (``SemanticMap(augment=...)``):

* ``tall_obstacles``: the obstacle band reaches ``agent_height + top_margin`` (1.38 m)
  instead of the camera height (0.88 m), so table tops and shelves the agent would
  hit with its head count.
* ``clear_free``: a cell where the current frame sees at least ``free_points`` floor
  points (below the band) is cleared of obstacles before the frame's obstacle points
  are written; an obstacle seen in the same frame wins. Stale obstacles (depth noise,
  moved pose) disappear once the floor under them is seen.
* ``stairs``: a separate stair map. Within ``stair_radius`` of the agent, a cell whose
  points show a floor stepped relative to the agent's (height in
  [``stair_step``, band bottom) above it, or ``stair_step`` or more below it: a step up,
  a step down or a stairwell) is marked; a cell seen level (within ``stair_step``) in
  a later frame is cleared. The map is relative to the agent's current floor, so
  climbing re-levels what was stepped. Far points are left out: depth error and slope
  make the step test unreliable there.
* ``remove_blobs``: obstacle components (8-connected) of fewer than
  ``min_blob_cells`` cells are dropped from the ``local_map`` the transform writes
  (a flood fill per component on the CPU, max-pool label propagation elsewhere;
  components touching the window's border are kept, their size is unknown).
* ``fill_holes``: a morphological closing (``hole_kernel`` square) of the explored
  channel of the written ``local_map``.

The last two filter the map the transform writes; the accumulated state keeps the raw
observations, so a filter never erases evidence a later frame would confirm.

>>> import torch
>>> m = torch.zeros(1, 8, 8, dtype=torch.bool); m[0, 1, 1] = True; m[0, 4:7, 3:7] = True
>>> int(remove_small_blobs(m, 3).sum()), int(m.sum())
(12, 13)
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numba
import numpy as np
import torch


@dataclass(frozen=True)
class MapAugment:
    """Which augmentation pieces run, and their parameters (see the module doc).

    Args:
        tall_obstacles: raise the obstacle band's top to ``agent_height + top_margin``.
        agent_height: the agent's height, metres.
        top_margin: headroom above ``agent_height``, metres (>= 0).
        clear_free: clear cells where the frame sees at least ``free_points`` floor
            points.
        free_points: floor points that clear a cell (>= 1).
        stairs: keep a stair map of stepped floor near the agent.
        stair_step: height difference, metres, from which a floor counts as stepped
            (> 0).
        stair_radius: horizontal metres from the agent within which points feed the
            stair map (> 0).
        remove_blobs: drop small obstacle components from the written ``local_map``.
        min_blob_cells: components of fewer cells are dropped (>= 1).
        fill_holes: close holes in the written map's explored channel.
        hole_kernel: side of the closing's square kernel, cells (odd, >= 1).

    Examples:
        >>> MapAugment().band_top(0.88), MapAugment(tall_obstacles=False).band_top(0.88)
        (1.38, 0.88)
        >>> off = MapAugment.off()
        >>> off.stairs, off.remove_blobs, off.min_blob_cells
        (False, False, 6)
    """

    tall_obstacles: bool = True
    agent_height: float = 0.88
    top_margin: float = 0.5
    clear_free: bool = True
    free_points: int = 3
    stairs: bool = True
    stair_step: float = 0.1
    stair_radius: float = 3.0  # the camera sees no floor nearer than about 1.4 m
    remove_blobs: bool = True
    min_blob_cells: int = 6
    fill_holes: bool = True
    hole_kernel: int = 3

    def __post_init__(self) -> None:
        if self.free_points < 1 or self.min_blob_cells < 1:
            raise ValueError(f"free_points={self.free_points} and min_blob_cells="
                             f"{self.min_blob_cells} must be >= 1")
        if self.hole_kernel < 1 or self.hole_kernel % 2 == 0:
            raise ValueError(f"hole_kernel={self.hole_kernel} must be odd and >= 1")
        if self.stair_step <= 0 or self.stair_radius <= 0 or self.top_margin < 0:
            raise ValueError(f"stair_step={self.stair_step}, stair_radius={self.stair_radius} "
                             f"must be > 0 and top_margin={self.top_margin} >= 0")

    @classmethod
    def off(cls) -> MapAugment:
        """Return the config with every piece switched off."""
        return cls(**{f.name: False for f in fields(cls) if f.type in (bool, "bool")})

    def band_top(self, default: float) -> float:
        """Return the top of the obstacle band: ``agent_height + top_margin`` if tall."""
        return self.agent_height + self.top_margin if self.tall_obstacles else default


def stair_points(height: torch.Tensor, distance: torch.Tensor, band_bottom: float,
                 aug: MapAugment) -> tuple[torch.Tensor, torch.Tensor]:
    """Return (stepped, level) masks of points ``height`` m above the agent's floor,
    ``distance`` m from it horizontally; only points within ``stair_radius`` count."""
    near = distance <= aug.stair_radius
    up = (height >= aug.stair_step) & (height < band_bottom)
    return near & (up | (height <= -aug.stair_step)), near & (height.abs() < aug.stair_step)


def _box_of(mask: torch.Tensor, margin: int) -> tuple[int, int, list, list] | None:
    """Return (height, width, row starts, column starts) of one crop size that holds
    every env's nonzero cells of ``mask`` (B, H, W) grown by ``margin``, clamped to the
    window; None where no cell is set. Off the CPU the crop is the whole window: its
    size would be a host read per call."""
    b, h, w = mask.shape
    if mask.device.type != "cpu":
        return _whole_window(mask)
    u8 = mask.view(torch.uint8)  # a bool's any() along a dim is 30-80x slower
    ends, rows = [], u8.amax(2)
    for lines, n in ((rows, h), (u8.amax(1), w)):
        first = (lines.argmax(1) - margin).clamp_min(0)
        last = (n - 1 - lines.flip(1).argmax(1) + margin).clamp_max(n - 1)
        ends.append((first, last))
    occupied = rows.amax(1) > 0
    if not bool(occupied.any()):
        return None
    (r0, r1), (c0, c1) = ends
    hc = int(torch.where(occupied, r1 - r0 + 1, 0).amax())
    wc = int(torch.where(occupied, c1 - c0 + 1, 0).amax())
    return hc, wc, r0.clamp_max(h - hc).tolist(), c0.clamp_max(w - wc).tolist()


def _whole_window(mask: torch.Tensor) -> tuple[int, int, list, list]:
    """Return the crop box of ``mask`` (B, H, W) that is the whole window."""
    b, h, w = mask.shape
    return h, w, [0] * b, [0] * b


def _crop(x: torch.Tensor, box: tuple[int, int, list, list]) -> torch.Tensor:
    """Return the (B, hc, wc) crops of ``x`` (B, H, W) at ``box`` (one slice copy per env:
    an indexed gather costs 100x more on CPU)."""
    hc, wc, r0, c0 = box
    if (hc, wc) == x.shape[1:]:
        return x
    starts = enumerate(zip(r0, c0, strict=True))
    return torch.stack([x[e, r:r + hc, c:c + wc] for e, (r, c) in starts])


def _uncrop(crops: torch.Tensor, box: tuple[int, int, list, list], shape: torch.Size
            ) -> torch.Tensor:
    """Return a zero (B, H, W) tensor of ``shape`` with ``crops`` written back at ``box``."""
    hc, wc, r0, c0 = box
    if (hc, wc) == shape[1:]:
        return crops
    out = crops.new_zeros(shape)
    for e, (r, c) in enumerate(zip(r0, c0, strict=True)):
        out[e, r:r + hc, c:c + wc] = crops[e]
    return out


def _pool(x: torch.Tensor, radius: int, op) -> torch.Tensor:
    """Return ``op`` (e.g. ``torch.maximum``) of ``x`` (..., H, W) over each cell's
    (2 radius + 1)-square of cells inside the tensor: ``max_pool2d(x, 2 r + 1, 1, r)``
    for the maximum, as rows then columns of shifted slices (10x faster on CPU)."""
    for dim in (-2, -1):
        n = x.shape[dim]
        r = min(radius, n - 1)
        if r == 0:
            continue
        # runs[j]: op over the j + 1 cells from each one on (no clone of x: 1/3 faster)
        runs, out = [x], torch.empty_like(x)
        for j in range(1, min(2 * r, n - 1) + 1):
            last = out.narrow(dim, r, n - j) if j == 2 * r else None
            runs.append(op(runs[-1].narrow(dim, 0, n - j), x.narrow(dim, j, n - j), out=last))
        for i in [*range(r), *range(max(r, n - r), n)] if 2 * r < n else range(n):
            start = max(0, i - r)  # the clipped windows at the ends
            out.narrow(dim, i, 1).copy_(runs[min(i + r, n - 1) - start].narrow(dim, start, 1))
        x = out
    return x


def _settled(lab: torch.Tensor, xi: torch.Tensor, min_cells: int, n: int
             ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Return the labels ``lab`` of the set cells ``xi`` (0/1) after ``min_cells - 2``
    neighbourhood maxima, and their neighbourhood's max and min over set cells (``n``:
    above every label)."""
    for _ in range(min_cells - 2):
        lab = _pool(lab, 1, torch.maximum) * xi
    return lab, _pool(lab, 1, torch.maximum), _pool(lab + (1 - xi) * n, 1, torch.minimum)


def _without_small_blobs_dense(mask: torch.Tensor, min_cells: int) -> torch.Tensor:
    """:func:`remove_small_blobs` over the whole window with dense counts: no host read,
    for off the CPU."""
    b, h, w = mask.shape
    n = h * w + 1
    xi = mask.to(torch.int32)
    lab = torch.arange(1, n, device=mask.device, dtype=torch.int32).view(1, h, w) * xi
    lab, hi, lo = _settled(lab, xi, min_cells, n)
    border = torch.ones(h, w, dtype=torch.bool, device=mask.device)
    border[1:-1, 1:-1] = False
    unstable = mask & ((hi != lab) | (lo != lab) | border)
    idx = lab.long().view(b, -1)
    size = torch.zeros(b, n, dtype=torch.int32, device=mask.device).scatter_add_(
        1, idx, xi.view(b, -1))
    bad = torch.zeros(b, n, dtype=torch.int32, device=mask.device).scatter_add_(
        1, idx, unstable.view(b, -1).to(torch.int32))
    small = (size < min_cells) & (bad == 0)
    return mask & ~small.gather(1, idx).view(b, h, w)


@numba.njit(cache=True)
def _clear_small_blobs(mask: np.ndarray, min_cells: int) -> None:
    """Clear, in place, the 8-connected components of fewer than ``min_cells`` set cells
    of ``mask`` (B, H, W) bool that touch no border of the window (one flood fill per
    component, each set cell visited once)."""
    b, h, w = mask.shape
    seen = np.zeros((h, w), np.bool_)
    queue = np.empty(h * w, np.int64)  # a component's cells: done [:head], to do [head:tail]
    for e in range(b):
        seen[:] = False
        for r0 in range(h):
            for c0 in range(w):
                if not mask[e, r0, c0] or seen[r0, c0]:
                    continue
                seen[r0, c0] = True
                queue[0], head, tail, border = r0 * w + c0, 0, 1, False
                while head < tail:
                    r, c = queue[head] // w, queue[head] % w
                    head += 1
                    border |= r == 0 or r == h - 1 or c == 0 or c == w - 1
                    for rr in range(max(r - 1, 0), min(r + 2, h)):
                        for cc in range(max(c - 1, 0), min(c + 2, w)):
                            if mask[e, rr, cc] and not seen[rr, cc]:
                                seen[rr, cc] = True
                                queue[tail] = rr * w + cc
                                tail += 1
                if tail < min_cells and not border:
                    for i in range(tail):
                        mask[e, queue[i] // w, queue[i] % w] = False


def remove_small_blobs(mask: torch.Tensor, min_cells: int) -> torch.Tensor:
    """Return ``mask`` (B, H, W) bool without 8-connected components of < ``min_cells``
    cells; components on the window's border are kept (their size is unknown).

    On the CPU a flood fill (numba) finds each component. Elsewhere, with no host read:
    each cell starts with its own label and takes its neighbourhood's maximum
    ``min_cells - 2`` times, so a component of n < min_cells cells (diameter <= n - 1)
    then carries one label; a label region whose cells all see only their own label
    among their neighbours is a whole component, and its size is its cell count.
    """
    if mask.device.type != "cpu":
        return _without_small_blobs_dense(mask, min_cells)
    out = mask.clone()
    _clear_small_blobs(out.numpy(), min_cells)
    return out


def close_holes(mask: torch.Tensor, kernel: int) -> torch.Tensor:
    """Return the morphological closing (dilate, then erode) of ``mask`` (B, H, W); cells
    outside the window count as neither set nor empty (max-pooling's padding). It runs
    on a crop of the set cells grown by ``2 (kernel // 2)``: a cell outside stays empty."""
    r = kernel // 2
    box = _box_of(mask, 2 * r)
    if box is None or r == 0:
        return mask.clone()
    x = _crop(mask, box)
    grown = _pool(x, r, torch.logical_or)
    return _uncrop(_pool(grown, r, torch.logical_and), box, mask.shape)
