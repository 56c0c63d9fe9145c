"""Top-down grids of a house at 5 cm: walking height, obstacles, navigable cells.

Per storey: ``height`` is the top of the walkable surface under each cell (floor slab
or stair step; NaN where there is none, e.g. over the stairwell opening); a cell is
*occupied* when a solid overlaps the agent's body band [h + max_climb, h + body height];
a *cliff* is a height jump above ``max_climb`` to a 4-neighbour. *Navigable* cells keep
the agent's radius from every occupied, cliff or floorless cell. Stair cells carry the
same height on both storeys, which is how the two storeys connect.

A blocked cell counts as its whole 5 cm square (an obstacle's footprint covers every
cell it overlaps), so a navigable cell's centre keeps at least the agent's radius from
every obstacle; the grid errs on the safe side by less than a cell.

>>> from torchnav.sim.house import generate_house
>>> g = nav_grid(generate_house(3))
>>> g.navigable.shape[0], round(g.navigable_area(), 0) > 40
(1, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from torchnav.categories import BACKGROUND
from torchnav.sim.scene import CYLINDER, House, Primitives

RESOLUTION = 0.05


@dataclass(frozen=True)
class AgentBody:
    """The agent's collision cylinder (Habitat ObjectNav / Gibson defaults).

    Args:
        radius: the cylinder's radius, metres; a navigable cell's centre is at least
            this far from every obstacle.
        height: the cylinder's height, metres (top of the body band).
        max_climb: largest step the agent walks up or down, metres (bottom of the body
            band; larger jumps between cells are cliffs).
        eye_height: height of the line of sight above the floor, metres (for
            ``NavGrid.eye_blocked``).

    Examples:
        >>> from torchnav.sim.house import generate_house
        >>> house = generate_house(3)
        >>> wide = nav_grid(house, AgentBody(radius=0.3)).navigable.sum()
        >>> bool(wide < nav_grid(house).navigable.sum())
        True
    """

    radius: float = 0.18
    height: float = 0.88
    max_climb: float = 0.2
    eye_height: float = 0.88


@dataclass(frozen=True)
class NavGrid:
    """Grids of one house, shape (S, Gy, Gx); cell (j, i) has centre origin + (i+.5, j+.5)*res.

    Attributes:
        origin: world (x, y) of the grid's corner (cell (0, 0)'s lower-left), metres.
        resolution: cell size, metres.
        height: (S, Gy, Gx) float32 walking height per storey, metres; NaN: no floor.
        occupied: (S, Gy, Gx) bool, a solid overlaps the agent's body band.
        eye_blocked: (S, Gy, Gx) bool, a solid crosses eye height (blocks line of sight).
        structure: (S, Gy, Gx) bool, walls, railings and stair sides in the body band.
        navigable: (S, Gy, Gx) bool, cells the agent's centre may occupy (at least the
            body's radius from every occupied, cliff or floorless cell's square).
        instance_cells: instance id -> flat (Gy * Gx) indices of its footprint cells.

    Examples:
        >>> from torchnav.sim.house import generate_house
        >>> g = nav_grid(generate_house(3))
        >>> row, col = g.cell_of(g.origin[0] + 0.07, g.origin[1] + 0.12)
        >>> int(row), int(col), g.shape == g.navigable.shape[1:]
        (2, 1, True)
    """

    origin: tuple[float, float]
    resolution: float
    height: np.ndarray
    occupied: np.ndarray
    eye_blocked: np.ndarray
    structure: np.ndarray  # walls, railings and stair sides in the body band
    navigable: np.ndarray
    instance_cells: dict[int, np.ndarray]  # instance id -> flat (Gy*Gx) indices of its footprint

    @property
    def shape(self) -> tuple[int, int]:
        return self.navigable.shape[1:]

    def navigable_area(self) -> float:
        """Return the navigable floor area in m^2 summed over storeys (stairs once)."""
        nav = self.navigable
        area = nav[0].sum()
        for s in range(1, nav.shape[0]):
            same = np.isclose(self.height[s], self.height[0], atol=1e-6) & nav[0]
            area += (nav[s] & ~same).sum()
        return float(area) * self.resolution**2

    def cell_of(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return integer (row, col) of world points (unclipped)."""
        col = np.floor((np.asarray(x) - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((np.asarray(y) - self.origin[1]) / self.resolution).astype(np.int64)
        return row, col


def footprint_cells(prims: Primitives, k: int, origin, res: float, shape) -> tuple[slice, slice,
                                                                                   np.ndarray]:
    """Return (rows, cols, mask) of the grid cells a prism's footprint overlaps.

    Args:
        prims: the prisms.
        k: index of the prism.
        origin: world (x, y) of the grid's corner, metres.
        res: cell size, metres.
        shape: (Gy, Gx) of the grid (the slices are clipped to it).
    """
    cx, cy = prims.center[k]
    hx, hy = prims.half[k]
    gy, gx = shape
    i0 = max(int(np.floor((cx - hx - origin[0]) / res)), 0)
    i1 = min(int(np.ceil((cx + hx - origin[0]) / res)), gx)
    j0 = max(int(np.floor((cy - hy - origin[1]) / res)), 0)
    j1 = min(int(np.ceil((cy + hy - origin[1]) / res)), gy)
    rows, cols = slice(j0, max(j1, j0)), slice(i0, max(i1, i0))
    if prims.kind[k] != CYLINDER:
        return rows, cols, np.ones((rows.stop - rows.start, cols.stop - cols.start), bool)
    xs = origin[0] + np.arange(i0, max(i1, i0)) * res
    ys = origin[1] + np.arange(j0, max(j1, j0)) * res
    dx = np.maximum(np.maximum(xs - cx, cx - (xs + res)), 0.0)
    dy = np.maximum(np.maximum(ys - cy, cy - (ys + res)), 0.0)
    return rows, cols, (dy[:, None] ** 2 + dx[None, :] ** 2) < hx**2


def _clearance_kernel(radius: float, res: float) -> np.ndarray:
    """Return the (2k+1, 2k+1) bool offsets whose cell square comes closer than
    ``radius`` to a cell's centre: a cell is navigable when none of them is blocked, so
    its centre keeps at least ``radius`` from every blocked cell's whole square.

    >>> _clearance_kernel(0.18, 0.05)[4].astype(int).tolist()  # the middle row
    [1, 1, 1, 1, 1, 1, 1, 1, 1]
    """
    k = int(np.ceil(radius / res + 0.5)) - 1
    d = np.maximum(np.abs(np.arange(-k, k + 1)) - 0.5, 0.0) * res
    return np.hypot(d[:, None], d[None, :]) < radius


def nav_grid(house: House, body: AgentBody = AgentBody(), res: float = RESOLUTION) -> NavGrid:
    """Return the grids of ``house`` for an agent ``body`` at ``res`` metres per cell."""
    prims = house.primitives
    x0, y0, x1, y1 = house.bounds
    origin = (x0 - 0.25, y0 - 0.25)
    shape = (int(np.ceil((y1 - y0 + 0.5) / res)), int(np.ceil((x1 - x0 + 0.5) / res)))
    n_storeys = house.num_storeys
    cells = [footprint_cells(prims, k, origin, res, shape) for k in range(prims.num)]
    height = np.full((n_storeys, *shape), np.nan)
    for k in np.flatnonzero(prims.walkable):
        r, c, m = cells[k]
        for s in range(n_storeys):
            if prims.storeys[k] >> s & 1:
                view = height[s, r, c]
                height[s, r, c] = np.where(m, np.fmax(view, prims.z[k, 1]), view)
    occupied = np.zeros((n_storeys, *shape), bool)
    eye = np.zeros((n_storeys, *shape), bool)
    structure = np.zeros((n_storeys, *shape), bool)
    instance_cells: dict[int, list] = {}
    for k in range(prims.num):
        r, c, m = cells[k]
        z0, z1 = prims.z[k]
        for s in range(n_storeys):
            if prims.walkable[k] and prims.storeys[k] >> s & 1:
                continue
            h = np.nan_to_num(height[s, r, c], nan=house.storeys[s][0])
            solid = m & (z0 < h + body.height) & (z1 > h + body.max_climb)
            occupied[s, r, c] |= solid
            if prims.semantic[k] == BACKGROUND:
                structure[s, r, c] |= solid
            eye[s, r, c] |= m & (z1 > h + body.eye_height) & (z0 < h + body.eye_height)
        if prims.instance[k] > 0:
            jj, ii = np.nonzero(m)
            instance_cells.setdefault(int(prims.instance[k]), []).append(
                (jj + r.start) * shape[1] + ii + c.start)
    blocked = occupied | np.isnan(height)
    padded = np.pad(height, ((0, 0), (1, 1), (1, 1)), constant_values=np.nan)
    centre = padded[:, 1:-1, 1:-1]
    for nb in (padded[:, :-2, 1:-1], padded[:, 2:, 1:-1], padded[:, 1:-1, :-2],
               padded[:, 1:-1, 2:]):
        with np.errstate(invalid="ignore"):
            blocked |= ~(np.abs(nb - centre) <= body.max_climb)
    reach = _clearance_kernel(body.radius, res)
    navigable = np.zeros_like(blocked)
    for s in range(n_storeys):
        navigable[s] = ~ndimage.binary_dilation(blocked[s], reach)
    return NavGrid(
        origin=origin,
        resolution=res,
        height=height.astype(np.float32),
        occupied=occupied,
        eye_blocked=eye,
        structure=structure,
        navigable=navigable,
        instance_cells={k: np.unique(np.concatenate(v)) for k, v in instance_cells.items()},
    )
