"""Exact batched distance fields on 8-neighbour occupancy grids (the planner's solver).

A field holds, for every cell of an (M, M) grid at ``resolution`` metres per cell, the
shortest-path length to the nearest goal cell through traversable cells: orthogonal
moves cost one cell, diagonal moves sqrt(2) cells and may not cut a blocked corner.
Goal cells count as traversable (an object's cells sit inside its obstacle footprint).
Each grid is solved by Dijkstra's algorithm on the grid itself (no graph to build),
compiled with numba (2-5x faster than scipy's csgraph on the CSR graph of the grid,
whose construction alone cost as much as the search), with a queue of unit-wide
distance buckets instead of a binary heap: every move costs at least a cell, so a
bucket's cells are final together (2.8x faster than the heap on the planner's
M = 480 grids, the same fields bit for bit; see ``_search``).

On an accelerator the same fields come from :func:`relaxed_distance_fields`, a batched
Bellman-Ford relaxation written in torch (every sweep relaxes all cells from their 8
neighbours at once; it stops when a sweep changes nothing), so the grids never leave
the device. ``distance_fields(..., solver="auto")`` picks it for non-CPU tensors; the
CPU default stays the numba search. Both give the same shortest-path sums; the torch
one adds them in float32 (a few 1e-5 m on a 240-cell map).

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


_BUCKETS = 4  # a cell at distance d only improves cells in buckets floor(d) + 1 and + 2


@numba.njit(cache=True)
def _search(free: np.ndarray, goal: np.ndarray, limit: float, dist: np.ndarray,
            done: np.ndarray, bucket: np.ndarray, count: np.ndarray, step: np.ndarray,
            side_r: np.ndarray, side_c: np.ndarray) -> None:
    """Settle ``dist`` (padded flat, (M + 2)^2, all inf) from ``goal`` (M, M) over
    ``free`` (padded flat, blocked border); cells farther than ``limit`` stay inf.

    Bucket k holds the cells whose distance lies in [k, k + 1). Every move costs at
    least one cell, so no cell of bucket k can improve another of the same bucket
    (``fl(d + cost) >= k + 1`` since rounding is monotone): once the buckets below k
    are done, bucket k's distances are final and its cells are expanded in any order.
    Each cell's distance is the least ``fl(d(u) + cost)`` over the neighbours u it
    can be reached from, as with a heap, so the fields are the same bit for bit.
    """
    m = goal.shape[0]
    w = m + 2
    pending = 0
    for r in range(m):
        for c in range(m):
            if goal[r, c]:
                v = (r + 1) * w + c + 1
                dist[v] = 0.0
                bucket[0, count[0]] = v
                count[0] += 1
                pending += 1
    k = 0
    while pending > 0:
        b = k % _BUCKETS
        n = count[b]
        for e in range(n):
            u = bucket[b, e]
            if done[u]:  # an older entry of a cell already expanded
                continue
            done[u] = True
            d = dist[u]
            for j in range(8):
                v = u + step[j]
                if not free[v]:
                    continue
                if j >= 4 and not (free[u + side_r[j]] and free[u + side_c[j]]):
                    continue  # a diagonal may not cut a blocked corner
                nd = d + _COST[j]
                if nd < dist[v] and nd <= limit:
                    dist[v] = nd
                    nb = int(nd) % _BUCKETS
                    bucket[nb, count[nb]] = v
                    count[nb] += 1
                    pending += 1
        pending -= n
        count[b] = 0
        k += 1


@numba.njit(cache=True)
def _dijkstra_batch(free: np.ndarray, goal: np.ndarray, limit: np.ndarray,
                    out: np.ndarray) -> None:
    """Write into ``out`` (R, M * M) the distances (cells) from ``goal`` (R, M, M) over
    ``free`` (R, M, M); cells farther than ``limit`` (R,) stay inf."""
    n, m = free.shape[0], free.shape[1]
    w = m + 2
    step = np.empty(8, np.int64)
    side_r = np.empty(8, np.int64)
    side_c = np.empty(8, np.int64)
    for j in range(8):
        step[j] = _DR[j] * w + _DC[j]
        side_r[j] = _DR[j] * w  # the corner cells (r + dr, c) and (r, c + dc)
        side_c[j] = _DC[j]
    bucket = np.empty((_BUCKETS, 9 * m * m), np.int32)  # <= 8 pushes a cell + the goals
    count = np.zeros(_BUCKETS, np.int64)
    padded = np.zeros(w * w, np.bool_)
    dist = np.empty(w * w)
    done = np.empty(w * w, np.bool_)
    for k in range(n):
        for r in range(m):
            for c in range(m):
                padded[(r + 1) * w + c + 1] = free[k, r, c]
        dist[:] = np.inf
        done[:] = False
        _search(padded, goal[k], limit[k], dist, done, bucket, count, step, side_r, side_c)
        for r in range(m):
            for c in range(m):
                out[k, r * m + c] = dist[(r + 1) * w + c + 1]


SOLVERS = ("auto", "numba", "torch")
_MOVES = ((0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1))


def relaxed_distance_fields(free: torch.Tensor, goal: torch.Tensor, limit: torch.Tensor,
                            check_every: int = 16, max_sweeps: int | None = None
                            ) -> torch.Tensor:
    """Return (R, M, M) float32 distances in cells by batched relaxation on ``free``'s device.

    ``free`` (traversable or goal) and ``goal`` are (R, M, M) bool, ``limit`` (R,)
    cells (inf: none). Each sweep sets every free cell to the least of its value and
    each neighbour's value plus the move's cost (a diagonal only where both cells
    beside it are free), then drops values beyond the limit; after ``check_every``
    sweeps the host checks once whether anything changed (the only synchronisation),
    and stops at convergence or after ``max_sweeps`` (default: M * M, past any path).

    >>> free = torch.ones(1, 3, 3, dtype=torch.bool); goal = torch.zeros_like(free)
    >>> goal[0, 0, 0] = True
    >>> relaxed_distance_fields(free, goal, torch.tensor([math.inf]))[0, 2].tolist()
    [2.0, 2.4142136573791504, 2.8284270763397217]
    """
    m = free.shape[-1]
    pad = torch.nn.functional.pad
    fp = pad(free, (1, 1, 1, 1), value=False)
    moves = []  # (dr, dc, the move's cost where it is allowed, inf where not)
    for dr, dc in _MOVES:  # pull from u = v - (dr, dc); corners (r, c - dc), (r - dr, c)
        ok = free & fp[:, 1 - dr:1 - dr + m, 1 - dc:1 - dc + m]
        if dr and dc:
            ok = ok & fp[:, 1:1 + m, 1 - dc:1 - dc + m] & fp[:, 1 - dr:1 - dr + m, 1:1 + m]
        moves.append((dr, dc, torch.where(ok, math.sqrt(2) if dr and dc else 1.0, math.inf)))
    inf = torch.tensor(math.inf, device=free.device)
    cap = limit.to(device=free.device, dtype=torch.float32)[:, None, None]
    field = torch.where(goal, 0.0, inf).float()
    for sweep in range(1, (max_sweeps or m * m) + 1):
        dp = pad(field, (1, 1, 1, 1), value=math.inf)
        best = field
        for dr, dc, cost in moves:
            best = torch.minimum(best, dp[:, 1 - dr:1 - dr + m, 1 - dc:1 - dc + m] + cost)
        best = torch.where(best > cap, inf, best)
        if sweep % check_every == 0 and torch.equal(best, field):
            break
        field = best
    return field


def distance_fields(traversable: torch.Tensor, goal: torch.Tensor, resolution: float = 0.05,
                    limit: torch.Tensor | None = None, solver: str = "auto") -> torch.Tensor:
    """Return (R, M, M) float32 distances in metres (inf where no goal is reachable).

    ``traversable`` and ``goal`` are (R, M, M) bool on any device; a grid without goal
    cells gets an all-inf field. With ``limit`` (R,) metres, a grid's search stops at
    its limit: cells farther from the goal read inf, nearer ones are exact (Dijkstra
    settles cells in order of distance), which saves the search of the far side of
    the map. ``solver``: ``"numba"`` (exact Dijkstra on the CPU, the tensors' round
    trip included), ``"torch"`` (:func:`relaxed_distance_fields` on the tensors' device)
    or ``"auto"`` (torch for non-CPU tensors, numba on the CPU).
    """
    if solver not in SOLVERS:
        raise ValueError(f"solver={solver!r}; allowed: {list(SOLVERS)}")
    if traversable.shape != goal.shape or traversable.dim() != 3 or \
            traversable.shape[-1] != traversable.shape[-2]:
        raise ValueError(f"traversable {tuple(traversable.shape)} and goal "
                         f"{tuple(goal.shape)} must both be (R, M, M)")
    n_grids, m = traversable.shape[0], traversable.shape[-1]
    if limit is not None and limit.shape != (n_grids,):
        raise ValueError(f"limit {tuple(limit.shape)} must be ({n_grids},)")
    if solver == "torch" or (solver == "auto" and traversable.device.type != "cpu"):
        cells = torch.full((n_grids,), math.inf, device=traversable.device) if limit is None \
            else limit.to(traversable.device).float() / resolution
        return relaxed_distance_fields(traversable | goal, goal, cells) * resolution
    goal_np = goal.cpu().contiguous().numpy()
    free = (traversable.cpu() | goal.cpu()).contiguous().numpy()
    cells = np.full(n_grids, np.inf) if limit is None else \
        limit.cpu().double().numpy() / resolution
    out = np.empty((n_grids, m * m))
    _dijkstra_batch(free, goal_np, cells, out)
    field = torch.from_numpy((out * resolution).astype(np.float32))
    return field.view(n_grids, m, m).to(traversable.device)
