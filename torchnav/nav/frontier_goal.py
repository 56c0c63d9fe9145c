"""``FrontierGoal``: FSE-style frontier goals with ``default``/``nearest``/``farthest`` selection.

Frontiers are found on the whole explored map (``global_map``: the global map pooled
to 10 cm cells), not only in the local window, so a window edge inside an explored
room is never taken for a frontier. Frontier cells are the edge of the largest
explored free region (explored, not obstacle; 4-connected) next to unexplored space,
minus obstacles dilated by
``obstacle_dilation`` cells. They are grouped into 8-connected clusters; clusters of
more than ``min_cells`` cells whose centroid lies within ``band`` metres of the agent
are candidates. ``default`` picks the largest cluster (FSE), ``nearest`` / ``farthest``
the one whose centroid is nearest / farthest. The goal is the cluster cell closest to
its centroid, handed on as a (row, col) fraction of the local map (clamped to its
edge when it lies outside the window). Without a candidate (say the first frame shows only
a wall) the goal is ``fallback`` metres behind the agent.

Labelling uses scipy.ndimage on the CPU, once per high-level step for the whole batch
(the envs are planes of one 3-D array that are not connected to each other).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from scipy import ndimage
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from torchnav import keys
from torchnav.map_channels import EXPLORED, OBSTACLE
from torchnav.nav.dilation import disk_dilation

SELECTIONS = ("default", "nearest", "farthest")
_PLANE4 = np.array([[[0, 0, 0], [0, 0, 0], [0, 0, 0]],
                    [[0, 1, 0], [1, 1, 1], [0, 1, 0]],
                    [[0, 0, 0], [0, 0, 0], [0, 0, 0]]], bool)
_PLANE8 = np.zeros((3, 3, 3), bool)
_PLANE8[1] = True


def _label_planes(labels: np.ndarray, n: int) -> np.ndarray:
    """Return (n + 1,) the plane (env) of each label of (B, M, M) ``labels``."""
    plane = np.zeros(n + 1, np.int64)
    plane[labels.ravel()] = np.repeat(np.arange(labels.shape[0]), labels[0].size)
    return plane


def _best_per_plane(score: np.ndarray, plane: np.ndarray, planes: int) -> np.ndarray:
    """Return (planes,) the label of highest finite ``score`` in each plane (-1: none)."""
    cand = np.flatnonzero(np.isfinite(score))
    order = cand[np.lexsort((score[cand], plane[cand]))]  # last of a plane scores highest
    best = np.full(planes, -1)
    best[plane[order]] = order
    return best


def frontier_map(local_map: torch.Tensor, obstacle_dilation: int = 2) -> torch.Tensor:
    """Return (B, M, M) bool frontier cells of a (B, C, M, M) semantic map."""
    explored = local_map[:, EXPLORED].bool()  # not > 0: 10x slower on the CPU
    obstacle = local_map[:, OBSTACLE].bool()
    free = (explored & ~obstacle).cpu().numpy()
    labels, n = ndimage.label(free, structure=_PLANE4)
    sizes = np.bincount(labels.ravel(), minlength=n + 1).astype(np.float64)
    sizes[0] = -np.inf  # label 0 is not a region
    best = _best_per_plane(sizes, _label_planes(labels, n), labels.shape[0])
    region = torch.from_numpy((labels == best[:, None, None]) & (best[:, None, None] > 0))
    region = region.to(local_map.device)
    unknown = F.pad(~explored, (1, 1, 1, 1), value=True)  # beyond the window: unknown
    next_to_unknown = disk_dilation(unknown, 1)[:, 1:-1, 1:-1]
    return region & next_to_unknown & ~disk_dilation(obstacle, obstacle_dilation)


class FrontierClusters(NamedTuple):
    """Frontier clusters of a batch, one entry per label (label 0 is no cluster).

    Attributes:
        plane: (n + 1,) int64 env (batch index) of each label.
        size: (n + 1,) float64 frontier cells of each cluster.
        dist: (n + 1,) metres from the agent to the cluster's centroid.
        ok: (n + 1,) bool, a candidate: more than ``min_cells`` cells, centroid inside
            the band.
        cell: (n + 1, 2) int64 (row, col) in the pooled global map of the cluster cell
            nearest its centroid.

    Examples:
        >>> from tensordict import TensorDict
        >>> gm = torch.zeros(1, 4, 40, 40, dtype=torch.uint8)
        >>> gm[0, 1, 10:30, 5:20] = 1  # one explored block: a single frontier ring
        >>> td = TensorDict({"global_map": gm, "global_map_origin": torch.zeros(1, 2),
        ...                  "pose": torch.tensor([[1.2, 2.0, 0.0]])}, [1])
        >>> c = frontier_clusters(td, band=(0.0, 100.0))
        >>> c.ok.tolist(), int(c.size[1]), c.cell[1].tolist()  # the ring of a 20 x 15 block
        ([False, True], 66, [19, 5])
    """

    plane: np.ndarray  # (n + 1,) env of each label
    size: np.ndarray  # (n + 1,) cells
    dist: np.ndarray  # (n + 1,) metres from the agent to the centroid
    ok: np.ndarray  # (n + 1,) bool: a candidate (big enough, inside the band)
    cell: np.ndarray  # (n + 1, 2) (row, col) of the cluster cell nearest its centroid


def frontier_clusters(td: TensorDictBase, min_cells: int = 4,
                      band: tuple[float, float] = (1.0, 1e9), obstacle_dilation: int = 2,
                      resolution: float = 0.05) -> FrontierClusters:
    """Return the frontier clusters of the pooled ``global_map`` in ``td``."""
    lm, pose, origin = td[keys.GLOBAL_MAP], td[keys.POSE], td[keys.GLOBAL_MAP_ORIGIN]
    m = lm.shape[-1]
    res = 2 * resolution  # the pooled global map's cells
    front = frontier_map(lm, obstacle_dilation).cpu().numpy()
    labels, n = ndimage.label(front, structure=_PLANE8)
    flat = labels.ravel()
    sizes = np.bincount(flat, minlength=n + 1).astype(np.float64)
    rr, cc = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    rr = np.broadcast_to(rr, labels.shape).ravel()
    cc = np.broadcast_to(cc, labels.shape).ravel()
    with np.errstate(invalid="ignore", divide="ignore"):
        cen_r = np.bincount(flat, rr, n + 1) / sizes
        cen_c = np.bincount(flat, cc, n + 1) / sizes
    plane = _label_planes(labels, n)
    agent = ((pose[:, :2] - origin) / res).flip(-1).cpu().numpy()  # (row, col)
    dist = np.hypot(cen_r - agent[plane, 0], cen_c - agent[plane, 1]) * res
    ok = (sizes > min_cells) & (dist >= band[0]) & (dist <= band[1])
    ok[0] = False
    inside = np.flatnonzero(flat)  # the cluster cell nearest the centroid (first on ties)
    d2 = (rr[inside] - cen_r[flat[inside]]) ** 2 + (cc[inside] - cen_c[flat[inside]]) ** 2
    order = inside[np.lexsort((d2, flat[inside]))]
    first = np.ones(order.shape[0], bool)
    first[1:] = flat[order[1:]] != flat[order[:-1]]
    pick = order[first] % (m * m)
    cell = np.zeros((n + 1, 2), np.int64)
    cell[flat[order[first]], 0], cell[flat[order[first]], 1] = pick // m, pick % m
    return FrontierClusters(plane, sizes, dist, ok, cell)


def local_fraction(cells: torch.Tensor, td: TensorDictBase, map_size: int, resolution: float
                   ) -> torch.Tensor:
    """Return (..., 2) pooled-global-map ``cells`` (row, col) as local-map fractions."""
    res = 2 * resolution
    origin = td[keys.GLOBAL_MAP_ORIGIN].view(-1, *([1] * (cells.dim() - 2)), 2)
    world = origin + (cells.float().flip(-1) + 0.5) * res
    local = td[keys.MAP_ORIGIN].view_as(origin)
    return ((world - local) / (map_size * resolution)).flip(-1).clamp(0.0, 1.0)


def fallback_cell(td: TensorDictBase, fallback: float, resolution: float) -> np.ndarray:
    """Return (B, 2) the pooled-map cell ``fallback`` metres behind each agent."""
    pose, origin = td[keys.POSE], td[keys.GLOBAL_MAP_ORIGIN]
    m, res = td[keys.GLOBAL_MAP].shape[-1], 2 * resolution
    agent = ((pose[:, :2] - origin) / res).flip(-1).cpu().numpy()
    yaw = pose[:, 2].cpu().numpy()
    behind = agent - fallback / res * np.stack([np.sin(yaw), np.cos(yaw)], -1)
    return np.clip(behind, 0, m - 1)


class FrontierGoal(TensorDictModuleBase):
    """Frontier goal policy; see the module doc.

    Args:
        selection: which candidate cluster: ``"default"`` (largest), ``"nearest"`` or
            ``"farthest"`` (by centroid distance).
        map_size: side of the local map, cells (goals are fractions of it).
        min_cells: clusters need more than ``min_cells`` frontier cells.
        band: (near, far) metres from the agent within which a cluster's centroid must
            lie.
        obstacle_dilation: radius, in cells of the pooled global map, of the obstacle
            dilation that removes frontier cells.
        fallback: metres behind the agent of the goal used without a candidate.
        resolution: metres per local-map cell (the pooled global map's are twice that).

    Examples:
        >>> from tensordict import TensorDict
        >>> gm = torch.zeros(1, 4, 40, 40, dtype=torch.uint8)
        >>> gm[0, 1, 10:30, 5:20] = 1  # explored free block (10 cm cells): its frontier is its edge
        >>> td = TensorDict({"global_map": gm, "global_map_origin": torch.zeros(1, 2),
        ...                  "local_map_origin": torch.zeros(1, 2),
        ...                  "pose": torch.tensor([[1.2, 2.0, 0.0]])}, [1])
        >>> goal = FrontierGoal(map_size=40, band=(0.0, 100.0))(td)["goal"][0]  # a 2 m window
        >>> [round(v, 3) for v in goal.tolist()]  # the edge cell nearest the block's centre
        [0.975, 0.275]
    """

    def __init__(self, selection: str = "default", map_size: int = 240, min_cells: int = 4,
                 band: tuple[float, float] = (1.0, 1e9), obstacle_dilation: int = 2,
                 fallback: float = 3.0, resolution: float = 0.05):
        super().__init__()
        if selection not in SELECTIONS:
            raise ValueError(f"selection={selection!r}; allowed: {list(SELECTIONS)}")
        self.in_keys = [keys.GLOBAL_MAP, keys.GLOBAL_MAP_ORIGIN, keys.POSE, keys.MAP_ORIGIN]
        self.out_keys = [keys.GOAL]
        self.selection, self.min_cells, self.band = selection, min_cells, band
        self.obstacle_dilation, self.fallback = obstacle_dilation, fallback
        self.m, self.res = map_size, resolution

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        c = frontier_clusters(td, self.min_cells, self.band, self.obstacle_dilation, self.res)
        score = {"default": c.size, "nearest": -c.dist, "farthest": c.dist}[self.selection]
        best = _best_per_plane(np.where(c.ok, score, -np.inf), c.plane, td.batch_size[0])
        cell = np.where((best >= 0)[:, None], c.cell[np.maximum(best, 0)],
                        fallback_cell(td, self.fallback, self.res))
        goal = torch.from_numpy(cell).to(td[keys.POSE].device)
        return td.set(keys.GOAL, local_fraction(goal, td, self.m, self.res))
