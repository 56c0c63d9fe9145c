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
  (found by iterative max-pool label propagation; components touching the window's
  border are kept, their size is unknown).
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

import torch
import torch.nn.functional as F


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


def remove_small_blobs(mask: torch.Tensor, min_cells: int) -> torch.Tensor:
    """Return ``mask`` (B, H, W) bool without 8-connected components of < ``min_cells``.

    Each cell starts with its own label and takes its neighbourhood's maximum
    ``min_cells - 2`` times: a component of n < min_cells cells (diameter <= n - 1) then
    carries one label. A label region whose cells all see only their own label among
    their neighbours is a whole component, and its size is its cell count.
    """
    b, h, w = mask.shape
    x = mask[:, None].float()
    lab = torch.arange(1, h * w + 1, device=mask.device, dtype=torch.float32).view(1, 1, h, w) * x
    for _ in range(min_cells - 2):
        lab = F.max_pool2d(lab, 3, 1, 1) * x
    hi = F.max_pool2d(lab, 3, 1, 1)
    lo = -F.max_pool2d(-torch.where(x > 0, lab, float(h * w + 1)), 3, 1, 1)
    border = torch.ones(h, w, dtype=torch.bool, device=mask.device)
    border[1:-1, 1:-1] = False
    unstable = (x > 0) & ((hi != lab) | (lo != lab) | border)
    idx = lab.long().view(b, -1)
    n = h * w + 1
    size = torch.zeros(b, n, device=mask.device).scatter_add_(1, idx, x.view(b, -1))
    bad = torch.zeros(b, n, device=mask.device).scatter_reduce_(
        1, idx, unstable.view(b, -1).float(), "amax")
    small = (size < min_cells) & (bad == 0)
    return mask & ~small.gather(1, idx).view(b, h, w)


def close_holes(mask: torch.Tensor, kernel: int) -> torch.Tensor:
    """Return the morphological closing (dilate, then erode) of ``mask`` (B, H, W)."""
    x = mask[:, None].float()
    grown = F.max_pool2d(x, kernel, 1, kernel // 2)
    return (-F.max_pool2d(-grown, kernel, 1, kernel // 2))[:, 0] > 0
