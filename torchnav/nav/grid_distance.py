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
def _neighbours(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the CSR column indices (m * m * 8,) of each cell's 8 moves (the cell itself
    where a move leaves the grid) and the row pointers (m * m + 1,) of one grid."""
    r, c = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    dst = []
    for dr, dc in _MOVES:
        ok = (r + dr >= 0) & (r + dr < m) & (c + dc >= 0) & (c + dc < m)
        dst.append(np.where(ok, (r + dr) * m + c + dc, r * m + c))
    return np.stack(dst, -1).ravel(), np.arange(0, m * m * 8 + 1, 8, dtype=np.int64)


def _shifted(a: torch.Tensor, dr: int, dc: int) -> torch.Tensor:
    """Return b with b[..., i, j] = a[..., i + dr, j + dc] (False off the grid)."""
    m = a.shape[-1]
    out = torch.zeros_like(a)
    out[..., max(0, -dr):m - max(0, dr), max(0, -dc):m - max(0, dc)] = \
        a[..., max(0, dr):m - max(0, -dr), max(0, dc):m - max(0, -dc)]
    return out


def _edge_weights(trav: torch.Tensor) -> np.ndarray:
    """Return (R, M * M * 8) float64 move costs in cells (inf where blocked) of grids
    ``trav`` (R, M, M) on the CPU: a move needs both cells, and a diagonal both
    orthogonal neighbours, traversable."""
    there = {move: trav & _shifted(trav, *move) for move in _MOVES}
    ok = [there[(dr, dc)] if dr == 0 or dc == 0 else
          there[(dr, dc)] & there[(dr, 0)] & there[(0, dc)] for dr, dc in _MOVES]
    weight = torch.tensor([math.hypot(dr, dc) for dr, dc in _MOVES], dtype=torch.float64)
    return torch.where(torch.stack(ok, -1), weight, math.inf).view(trav.shape[0], -1).numpy()


def distance_fields(traversable: torch.Tensor, goal: torch.Tensor, resolution: float = 0.05,
                    limit: torch.Tensor | None = None) -> torch.Tensor:
    """Return (R, M, M) float32 distances in metres (inf where no goal is reachable).

    ``traversable`` and ``goal`` are (R, M, M) bool on any device; a grid without goal
    cells gets an all-inf field. With ``limit`` (R,) metres, a grid's search stops at
    its limit: cells farther from the goal read inf, nearer ones are exact (Dijkstra
    settles cells in order of distance), which saves the search of the far side of
    the map. One scipy call per grid (the solver is a CPU library).
    """
    if traversable.shape != goal.shape or traversable.dim() != 3 or \
            traversable.shape[-1] != traversable.shape[-2]:
        raise ValueError(f"traversable {tuple(traversable.shape)} and goal "
                         f"{tuple(goal.shape)} must both be (R, M, M)")
    n_grids, m = traversable.shape[0], traversable.shape[-1]
    if limit is not None and limit.shape != (n_grids,):
        raise ValueError(f"limit {tuple(limit.shape)} must be ({n_grids},)")
    goal_cpu = goal.cpu()
    data = _edge_weights((traversable | goal).cpu())
    indices, indptr = _neighbours(m)
    sources = goal_cpu.view(n_grids, -1).numpy()
    cells = (np.inf if limit is None else limit.cpu().double().numpy() / resolution)
    out = np.full((n_grids, m * m), np.inf)
    for k in range(n_grids):
        src = np.flatnonzero(sources[k])
        if src.size:
            graph = csr_matrix((data[k], indices, indptr), shape=(m * m, m * m))
            out[k] = dijkstra(graph, indices=src, min_only=True,
                              limit=cells if limit is None else cells[k])
    field = torch.from_numpy((out * resolution).astype(np.float32))
    return field.view(n_grids, m, m).to(traversable.device)
