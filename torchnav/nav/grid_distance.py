"""Exact batched distance fields on 8-neighbour occupancy grids (the planner's solver).

A field holds, for every cell of an (M, M) grid at ``resolution`` metres per cell, the
shortest-path length to the nearest goal cell through traversable cells: orthogonal
moves cost one cell, diagonal moves sqrt(2) cells and may not cut a blocked corner.
Goal cells count as traversable (an object's cells sit inside its obstacle footprint).
Each grid is solved by Dijkstra's algorithm on the grid itself (a binary heap, no
graph to build), compiled with numba (2-5x faster than scipy's csgraph on the CSR
graph of the grid, whose construction alone cost as much as the search).

>>> import torch
>>> trav = torch.ones(1, 5, 5, dtype=torch.bool); trav[0, 1:4, 2] = False
>>> goal = torch.zeros(1, 5, 5, dtype=torch.bool); goal[0, 2, 4] = True
>>> round(float(distance_fields(trav, goal, resolution=1.0)[0, 2, 0]), 3)  # around the wall
6.828
"""

from __future__ import annotations

import math

import numba
import numpy as np
import torch

_DR = np.array([0, 1, 0, -1, 1, 1, -1, -1])
_DC = np.array([1, 0, -1, 0, 1, -1, 1, -1])
_COST = np.array([1.0, 1.0, 1.0, 1.0, math.sqrt(2), math.sqrt(2), math.sqrt(2), math.sqrt(2)])


@numba.njit(cache=True)
def _dijkstra(free: np.ndarray, goal: np.ndarray, limit: float, out: np.ndarray) -> None:
    """Write into ``out`` (M * M,) the distances (cells) from ``goal`` (M, M) over
    ``free`` (M, M); cells farther than ``limit`` stay inf."""
    m = free.shape[0]
    out[:] = np.inf
    cap = 8 * m * m + m * m
    heap_d = np.empty(cap)
    heap_i = np.empty(cap, dtype=np.int64)
    size = 0
    for v in range(m * m):
        if goal[v // m, v % m]:
            out[v] = 0.0
            heap_d[size], heap_i[size] = 0.0, v
            size += 1
    done = np.zeros(m * m, dtype=np.bool_)
    while size > 0:
        d, u = heap_d[0], heap_i[0]
        size -= 1
        last_d, last_i = heap_d[size], heap_i[size]
        k = 0  # sift the last entry down from the root
        while True:
            child = 2 * k + 1
            if child >= size:
                break
            if child + 1 < size and heap_d[child + 1] < heap_d[child]:
                child += 1
            if heap_d[child] >= last_d:
                break
            heap_d[k], heap_i[k] = heap_d[child], heap_i[child]
            k = child
        if size > 0:
            heap_d[k], heap_i[k] = last_d, last_i
        if done[u]:
            continue
        done[u] = True
        r, c = u // m, u % m
        for j in range(8):
            rr, cc = r + _DR[j], c + _DC[j]
            if rr < 0 or rr >= m or cc < 0 or cc >= m or not free[rr, cc]:
                continue
            if j >= 4 and not (free[rr, c] and free[r, cc]):
                continue
            nd = d + _COST[j]
            v = rr * m + cc
            if nd < out[v] and nd <= limit:
                out[v] = nd
                k = size  # sift the new entry up
                size += 1
                while k > 0 and heap_d[(k - 1) // 2] > nd:
                    heap_d[k], heap_i[k] = heap_d[(k - 1) // 2], heap_i[(k - 1) // 2]
                    k = (k - 1) // 2
                heap_d[k], heap_i[k] = nd, v


@numba.njit(cache=True)
def _dijkstra_batch(free: np.ndarray, goal: np.ndarray, limit: np.ndarray,
                    out: np.ndarray) -> None:
    for k in range(free.shape[0]):
        _dijkstra(free[k], goal[k], limit[k], out[k])


def distance_fields(traversable: torch.Tensor, goal: torch.Tensor, resolution: float = 0.05,
                    limit: torch.Tensor | None = None) -> torch.Tensor:
    """Return (R, M, M) float32 distances in metres (inf where no goal is reachable).

    ``traversable`` and ``goal`` are (R, M, M) bool on any device; a grid without goal
    cells gets an all-inf field. With ``limit`` (R,) metres, a grid's search stops at
    its limit: cells farther from the goal read inf, nearer ones are exact (Dijkstra
    settles cells in order of distance), which saves the search of the far side of
    the map.
    """
    if traversable.shape != goal.shape or traversable.dim() != 3 or \
            traversable.shape[-1] != traversable.shape[-2]:
        raise ValueError(f"traversable {tuple(traversable.shape)} and goal "
                         f"{tuple(goal.shape)} must both be (R, M, M)")
    n_grids, m = traversable.shape[0], traversable.shape[-1]
    if limit is not None and limit.shape != (n_grids,):
        raise ValueError(f"limit {tuple(limit.shape)} must be ({n_grids},)")
    goal_np = goal.cpu().contiguous().numpy()
    free = (traversable.cpu() | goal.cpu()).contiguous().numpy()
    cells = np.full(n_grids, np.inf) if limit is None else \
        limit.cpu().double().numpy() / resolution
    out = np.empty((n_grids, m * m))
    _dijkstra_batch(free, goal_np, cells, out)
    field = torch.from_numpy((out * resolution).astype(np.float32))
    return field.view(n_grids, m, m).to(traversable.device)
