"""Exact batched distance fields on 8-neighbour occupancy grids (the planner's solver).

A field holds, for every cell of an (M, M) grid at ``resolution`` metres per cell, the
shortest-path length to the nearest goal cell through traversable cells: orthogonal
moves cost one cell, diagonal moves sqrt(2) cells and may not cut a blocked corner.
Goal cells count as traversable (an object's cells sit inside its obstacle footprint).
All grids of a batch are solved by one Dijkstra call on a block-diagonal graph
(scipy's compiled csgraph), whose structure is built once per grid size.

>>> import torch
>>> trav = torch.ones(1, 5, 5, dtype=torch.bool); trav[0, 1:4, 2] = False
>>> goal = torch.zeros(1, 5, 5, dtype=torch.bool); goal[0, 2, 4] = True
>>> round(float(distance_fields(trav, goal, resolution=1.0)[0, 2, 0]), 3)  # around the wall
6.828
"""

from __future__ import annotations

import functools
import math

import numpy as np
import torch
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

_MOVES = ((0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


@functools.lru_cache(maxsize=8)
def _neighbours(m: int) -> np.ndarray:
    """Return (m * m * 8,) int64 destination of each cell's 8 moves (itself off-grid)."""
    r, c = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    dst = []
    for dr, dc in _MOVES:
        ok = (r + dr >= 0) & (r + dr < m) & (c + dc >= 0) & (c + dc < m)
        dst.append(np.where(ok, (r + dr) * m + c + dc, r * m + c))
    return np.stack(dst, -1).ravel()


def _shifted(a: torch.Tensor, dr: int, dc: int) -> torch.Tensor:
    """Return b with b[..., i, j] = a[..., i + dr, j + dc] (False off the grid)."""
    m = a.shape[-1]
    out = torch.zeros_like(a)
    out[..., max(0, -dr):m - max(0, dr), max(0, -dc):m - max(0, dc)] = \
        a[..., max(0, dr):m - max(0, -dr), max(0, dc):m - max(0, -dc)]
    return out


def distance_fields(traversable: torch.Tensor, goal: torch.Tensor, resolution: float = 0.05
                    ) -> torch.Tensor:
    """Return (R, M, M) float32 distances in metres (inf where no goal is reachable).

    ``traversable`` and ``goal`` are (R, M, M) bool on any device; a grid without goal
    cells gets an all-inf field.
    """
    if traversable.shape != goal.shape or traversable.dim() != 3 or \
            traversable.shape[-1] != traversable.shape[-2]:
        raise ValueError(f"traversable {tuple(traversable.shape)} and goal "
                         f"{tuple(goal.shape)} must both be (R, M, M)")
    n_grids, m = traversable.shape[0], traversable.shape[-1]
    n = m * m
    trav = (traversable | goal).cpu()
    ok = torch.stack([trav & _shifted(trav, dr, dc) & _shifted(trav, dr, 0)
                      & _shifted(trav, 0, dc) for dr, dc in _MOVES], -1)
    weight = torch.tensor([math.hypot(dr, dc) for dr, dc in _MOVES], dtype=torch.float64)
    data = torch.where(ok, weight, math.inf).view(-1).numpy()
    offsets = np.repeat(np.arange(n_grids, dtype=np.int64) * n, n * 8)
    indices = np.tile(_neighbours(m), n_grids) + offsets
    indptr = np.arange(0, n_grids * n * 8 + 1, 8, dtype=np.int64)
    graph = csr_matrix((data, indices, indptr), shape=(n_grids * n, n_grids * n))
    sources = np.flatnonzero(goal.reshape(-1).cpu().numpy())
    out = np.full(n_grids * n, np.inf)
    if sources.size:
        out = dijkstra(graph, indices=sources, min_only=True)
    field = torch.from_numpy((out * resolution).astype(np.float32))
    return field.view(n_grids, m, m).to(traversable.device)
