"""``FrontierCandidates``: the top-K frontier goals, the frontier action space's choices.

Frontier clusters are those of :class:`~torchnav.nav.frontier_goal.FrontierGoal` (same
map, thresholds and band); the K largest become ``frontier_goals`` (K, 2) (row, col)
fractions of the local map, ``frontier_features`` (K, 4) (row, col, log(1 + size) / 7,
centroid distance / 10 m) and ``frontier_mask`` (K,) (slot holds a cluster). Without any
cluster, slot 0 holds FrontierGoal's fallback (a point behind the agent) and is the
one valid choice; empty slots repeat slot 0's goal, so any index is safe to execute.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Binary, Bounded, Composite, Unbounded
from torchrl.envs.transforms import Transform

from torchnav import keys
from torchnav.nav.frontier_goal import fallback_cell, frontier_clusters, local_fraction

NUM_FRONTIER_FEATURES = 4


class FrontierCandidates(Transform):
    """Write the top-``k`` frontier goals, features and mask; see the module doc.

    Args:
        k: frontier slots (>= 1).
        map_size: side of the local map, cells (goals are fractions of it).
        min_cells: clusters need more than ``min_cells`` frontier cells.
        band: (near, far) metres from the agent within which a cluster's centroid must
            lie.
        obstacle_dilation: radius, in cells of the pooled global map, of the obstacle
            dilation that removes frontier cells.
        fallback: metres behind the agent of the goal used when there is no cluster.
        resolution: metres per local-map cell (the pooled global map's are twice that).

    Examples:
        >>> from tensordict import TensorDict
        >>> gm = torch.zeros(1, 4, 40, 40, dtype=torch.uint8)
        >>> gm[0, 1, 10:30, 5:20] = 1  # one explored block: a single frontier ring
        >>> td = TensorDict({"global_map": gm, "global_map_origin": torch.zeros(1, 2),
        ...                  "local_map_origin": torch.zeros(1, 2),
        ...                  "pose": torch.tensor([[1.2, 2.0, 0.0]])}, [1])
        >>> out = FrontierCandidates(3, map_size=40, band=(0.0, 100.0)).candidates(td)
        >>> out["frontier_mask"].tolist()
        [[True, False, False]]
    """

    def __init__(self, k: int = 8, map_size: int = 240, min_cells: int = 4,
                 band: tuple[float, float] = (1.0, 1e9), obstacle_dilation: int = 2,
                 fallback: float = 3.0, resolution: float = 0.05):
        if k < 1:
            raise ValueError(f"num_candidates={k} must be >= 1")
        super().__init__(in_keys=[keys.GLOBAL_MAP, keys.GLOBAL_MAP_ORIGIN, keys.POSE,
                                  keys.MAP_ORIGIN],
                         out_keys=[keys.FRONTIER_GOALS, keys.FRONTIER_FEATURES,
                                   keys.FRONTIER_MASK])
        self.k, self.m, self.res = k, map_size, resolution
        self.min_cells, self.band, self.dilation = min_cells, band, obstacle_dilation
        self.fallback = fallback

    def candidates(self, td: TensorDictBase) -> TensorDict:
        """Return the three entries for ``td`` (a batch with the map entries)."""
        b, k = td.batch_size[0], self.k
        c = frontier_clusters(td, self.min_cells, self.band, self.dilation, self.res)
        cand = np.flatnonzero(c.ok)
        order = cand[np.lexsort((-c.size[cand], c.plane[cand]))]  # by env, largest first
        plane = c.plane[order]
        rank = np.arange(order.shape[0]) - np.searchsorted(plane, plane, side="left")
        keep = rank < k
        plane, rank, order = plane[keep], rank[keep], order[keep]
        cells = np.repeat(fallback_cell(td, self.fallback, self.res)[:, None], k, 1)
        size, dist = np.zeros((b, k)), np.full((b, k), self.fallback)
        mask = np.zeros((b, k), bool)
        cells[plane, rank], mask[plane, rank] = c.cell[order], True
        size[plane, rank], dist[plane, rank] = c.size[order], c.dist[order]
        mask[:, 0] |= ~mask.any(1)
        empty = ~mask
        cells = np.where(empty[..., None], cells[:, :1], cells)
        dev = td[keys.POSE].device
        goals = local_fraction(torch.from_numpy(cells).to(dev), td, self.m, self.res)
        extra = torch.from_numpy(np.stack([np.log1p(size) / 7.0, dist / 10.0], -1)).float()
        feats = torch.cat([goals, extra.to(dev)], -1) * torch.from_numpy(mask[..., None]).to(dev)
        return TensorDict({keys.FRONTIER_GOALS: goals, keys.FRONTIER_FEATURES: feats,
                           keys.FRONTIER_MASK: torch.from_numpy(mask).to(dev)}, [b])

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        return next_tensordict.update(self.candidates(next_tensordict))

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        return self._call(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        b, dev, k = observation_spec.shape, observation_spec.device, self.k
        observation_spec[keys.FRONTIER_GOALS] = Bounded(0.0, 1.0, (*b, k, 2), device=dev)
        observation_spec[keys.FRONTIER_FEATURES] = Unbounded(
            (*b, k, NUM_FRONTIER_FEATURES), device=dev)
        observation_spec[keys.FRONTIER_MASK] = Binary(n=k, shape=(*b, k), dtype=torch.bool,
                                                      device=dev)
        return observation_spec


