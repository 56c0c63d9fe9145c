"""Geodesic distance fields on the 5 cm grid and ObjectNav success regions.

Distances are shortest paths on a 16-neighbour grid graph (moves (1,0), (1,1), (2,1)
and their symmetries, no corner cutting), which overestimates the Euclidean length of
a straight free path by at most 2.7%. Both storeys live in one graph: stair cells are
the same node on both storeys, so distances run up and down the stairs.

The success region of an episode is the set of navigable cells where calling stop
succeeds, under one of three rules (``success_rule``; see ``docs/benchmark.md``):

* ``"geodesic"`` (the default): within ``success_distance`` (1.0 m) of an instance of
  the goal category on the episode's storey, measured on the grid around walls
  (furniture does not block it: an object on a stand is reached from beside the
  stand). A stop on the far side of a wall does not count.
* ``"semexp_circle"``: SemExp's code for Gibson: within a plain 1.0 m disk around the
  instance's footprint (a morphological dilation), through walls.
* ``"habitat"``: Habitat's ObjectNav rule: view points are navigable cells within
  1.0 m that see the object at eye level, and success means being within 0.1 m
  (geodesic) of a view point.

>>> from torchnav.sim.house import generate_house
>>> from torchnav.sim.occupancy import nav_grid
>>> h = generate_house(3); g = nav_grid(h)
>>> region = success_region(h, g, category=4, storey=0)  # toilet
>>> field = distance_field(GridGraph(g.navigable, g.height), region)
>>> float(field[region].max())
0.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from torchnav.sim.occupancy import NavGrid
from torchnav.sim.scene import House

_MOVES = (  # (dy, dx, cells that must be free in between)
    (0, 1, ()),
    (1, 0, ()),
    (1, 1, ((0, 1), (1, 0))),
    (1, -1, ((0, -1), (1, 0))),
    (1, 2, ((0, 1), (1, 1))),
    (2, 1, ((1, 0), (1, 1))),
    (1, -2, ((0, -1), (1, -1))),
    (2, -1, ((1, 0), (1, -1))),
)
SUCCESS_RULES = ("geodesic", "semexp_circle", "habitat")


def _shift(a: np.ndarray, dy: int, dx: int, fill) -> np.ndarray:
    """Return b with b[..., j, i] = a[..., j + dy, i + dx] (``fill`` outside)."""
    out = np.full_like(a, fill)
    gy, gx = a.shape[-2:]
    ys, yd = (slice(dy, gy), slice(0, gy - dy)) if dy >= 0 else (slice(0, gy + dy),
                                                                 slice(-dy, gy))
    xs, xd = (slice(dx, gx), slice(0, gx - dx)) if dx >= 0 else (slice(0, gx + dx),
                                                                 slice(-dx, gx))
    out[..., yd, xd] = a[..., ys, xs]
    return out


@dataclass
class GridGraph:
    """The walkable cells of all storeys as one sparse graph (edge weights in metres).

    Cells of two storeys with the same walking height (stair cells) share one node.

    Args:
        mask: (S, Gy, Gx) bool, the cells that are nodes (e.g. ``NavGrid.navigable``).
        height: (S, Gy, Gx) walking height of every cell, metres (NaN: no floor).
        resolution: cell size in metres (the length of a (1, 0) move).
        max_climb: largest height difference, metres, an edge may bridge.

    Attributes:
        node: (S, Gy, Gx) int64 node id of every cell, -1 where not walkable.
        matrix: (N, N) symmetric sparse matrix of edge lengths in metres.

    Examples:
        >>> g = GridGraph(np.ones((1, 1, 3), bool), np.zeros((1, 1, 3)))
        >>> g.node.tolist()
        [[[0, 1, 2]]]
        >>> round(float(distance_field(g, np.array([[[True, False, False]]]))[0, 0, 2]), 3)
        0.1
    """

    node: np.ndarray  # (S, Gy, Gx) int64 node id, -1 where not walkable
    matrix: csr_matrix

    def __init__(self, mask: np.ndarray, height: np.ndarray, resolution: float = 0.05,
                 max_climb: float = 0.2):
        mask = np.asarray(mask, bool)
        n_storeys, gy, gx = mask.shape
        node = np.full(mask.shape, -1, np.int64)
        count = 0
        for s in range(n_storeys):
            fresh = mask[s].copy()
            for t in range(s):  # same surface (stairs) already numbered on a lower storey
                same = mask[t] & np.isclose(height[s], height[t], atol=1e-6) & fresh
                node[s][same] = node[t][same]
                fresh &= ~same
            node[s][fresh] = np.arange(count, count + fresh.sum())
            count += int(fresh.sum())
        rows, cols, weights = [], [], []
        for s in range(n_storeys):
            m, h = mask[s], np.nan_to_num(height[s], nan=-1e9)
            for dy, dx, between in _MOVES:
                ok = m & _shift(m, dy, dx, False)
                ok &= np.abs(_shift(h, dy, dx, -1e9) - h) <= max_climb
                for by, bx in between:
                    ok &= _shift(m, by, bx, False)
                a = node[s][ok]
                b = _shift(node[s], dy, dx, -1)[ok]
                rows.append(a)
                cols.append(b)
                weights.append(np.full(a.shape, np.hypot(dy, dx) * resolution))
        r, c, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
        if n_storeys > 1:  # stair cells shared by two storeys repeat edges: drop repeats
            keep = r != c  # (one storey: every move is listed once, so no edge repeats)
            pairs = np.unique(np.stack([np.minimum(r, c), np.maximum(r, c), w * 1e6]).T[keep],
                              axis=0)
            r, c = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
            w = pairs[:, 2] / 1e6
        self.node = node
        self.matrix = csr_matrix((np.concatenate([w, w]), (np.concatenate([r, c]),
                                                           np.concatenate([c, r]))),
                                 shape=(count, count))


def distance_field(graph: GridGraph, sources: np.ndarray, limit: float = np.inf) -> np.ndarray:
    """Return (S, Gy, Gx) float32 metres to the nearest source cell (inf if unreachable)."""
    src = np.unique(graph.node[np.asarray(sources, bool) & (graph.node >= 0)])
    out = np.full(graph.node.shape, np.inf, np.float32)
    if src.size == 0:
        return out
    d = dijkstra(graph.matrix, directed=False, indices=src, min_only=True, limit=limit)
    valid = graph.node >= 0
    out[valid] = d[graph.node[valid]]
    return out


def instance_mask(grid: NavGrid, instance: int) -> np.ndarray:
    """Return the (Gy, Gx) footprint mask of one object instance."""
    m = np.zeros(grid.shape, bool)
    m.flat[grid.instance_cells[instance]] = True
    return m


def success_region(house: House, grid: NavGrid, category: int, storey: int,
                   rule: str = "geodesic", success_distance: float = 1.0,
                   viewpoint_radius: float = 0.1) -> np.ndarray:
    """Return the (S, Gy, Gx) bool mask of cells where stopping succeeds.

    Empty if the category has no instance on ``storey``; see the module doc for rules.

    Args:
        house: the house.
        grid: its navigation grids.
        category: the goal's ``torchnav.categories`` id.
        storey: the storey whose instances count (the region lies on it).
        rule: ``"geodesic"``, ``"semexp_circle"`` or ``"habitat"``.
        success_distance: largest distance, metres, from an instance's footprint
            (around walls; straight through them for ``"semexp_circle"``).
        viewpoint_radius: habitat rule: geodesic metres from a view point.
    """
    if rule not in SUCCESS_RULES:
        raise ValueError(f"success_rule={rule!r} is unknown; allowed: {list(SUCCESS_RULES)}")
    region = np.zeros(grid.navigable.shape, bool)
    instances = [o.instance_id for o in house.objects
                 if o.semantic == category and o.storey == storey]
    if not instances:
        return region
    free = ~grid.structure[storey] & ~np.isnan(grid.height[storey])
    free_graph = (None if rule == "semexp_circle" else
                  GridGraph(free[None], grid.height[storey][None], grid.resolution, np.inf))
    for inst in instances:
        foot = instance_mask(grid, inst)
        if rule == "semexp_circle":
            near = ndimage.distance_transform_edt(~foot) * grid.resolution
        else:
            near = distance_field(free_graph, (foot & free)[None], success_distance)[0]
        near = near <= success_distance
        cand = near & grid.navigable[storey]
        if rule == "habitat":
            cand &= _sees(grid, storey, foot, cand)
        region[storey] |= cand
    if rule == "habitat" and region.any():
        nav_graph = GridGraph(grid.navigable, grid.height, grid.resolution)
        region = distance_field(nav_graph, region, viewpoint_radius) <= viewpoint_radius
    return region


def _sees(grid: NavGrid, storey: int, foot: np.ndarray, cand: np.ndarray) -> np.ndarray:
    """Cells of ``cand`` with an eye-level line of sight to the nearest footprint cell."""
    _, (ty, tx) = ndimage.distance_transform_edt(~foot, return_indices=True)
    jj, ii = np.nonzero(cand)
    blocked = grid.eye_blocked[storey] & ~foot
    ok = np.ones(jj.shape, bool)
    for f in np.linspace(0.0, 1.0, 24)[1:-1]:
        yj = np.rint(jj + f * (ty[jj, ii] - jj)).astype(np.int64)
        xi = np.rint(ii + f * (tx[jj, ii] - ii)).astype(np.int64)
        ok &= ~blocked[yj, xi]
    out = np.zeros_like(cand)
    out[jj[ok], ii[ok]] = True
    return out
