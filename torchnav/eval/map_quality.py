"""How well a semantic map matches the house: obstacle IoU and category-cell distances.

The truth is rasterised on the map's own grid (same origin and cells), so no
resampling blurs the comparison. A cell is a true obstacle when its *centre* lies
inside the footprint of a prism that overlaps the obstacle band above the storey's
floor (not the navigation grid's occupancy, which marks every cell a footprint
touches and uses the body band 0.2-0.88 m).

The mapper sees surfaces: a point on a face at x0 lands in the cell containing x0,
whose centre is inside the solid only half the time. Either raster (centre inside, or
touched) is thus off by up to one cell at every face, and which one a face falls on
depends only on where the face sits inside its cell. :func:`obstacle_iou` therefore
compares with a one-cell tolerance: a mapped cell is right when a true cell lies in
its 3x3 neighbourhood, a true cell is found when a mapped cell lies in its 3x3
neighbourhood, and IoU = TP / (TP + FP + FN). Cells are compared only where the map has
seen something (``explored``). With ``tolerance=0`` it is the plain IoU.

>>> import numpy as np
>>> from torchnav.sim.house import generate_house
>>> h = generate_house(3)
>>> obst = true_obstacles(h, 0, (h.bounds[0], h.bounds[1]), (40, 40), 0.05)
>>> obst.dtype, obst.shape
(dtype('bool'), (40, 40))
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from torchnav.sim.scene import CYLINDER, House


def _centres_inside(house: House, ks: np.ndarray, origin, shape, res: float) -> np.ndarray:
    p = house.primitives
    gy, gx = shape
    xs = origin[0] + (np.arange(gx) + 0.5) * res
    ys = origin[1] + (np.arange(gy) + 0.5) * res
    out = np.zeros(shape, bool)
    for k in ks:
        (cx, cy), (hx, hy) = p.center[k], p.half[k]
        c0, c1 = np.searchsorted(xs, [cx - hx, cx + hx])
        r0, r1 = np.searchsorted(ys, [cy - hy, cy + hy])
        if c0 >= c1 or r0 >= r1:
            continue
        if p.kind[k] == CYLINDER:
            inside = (xs[None, c0:c1] - cx) ** 2 + (ys[r0:r1, None] - cy) ** 2 <= hx**2
            out[r0:r1, c0:c1] |= inside
        else:
            out[r0:r1, c0:c1] = True
    return out


def true_obstacles(house: House, storey: int, origin: tuple[float, float],
                   shape: tuple[int, int], res: float,
                   band: tuple[float, float] = (0.25, 0.88)) -> np.ndarray:
    """Return (Gy, Gx) bool: cells whose centre is inside a prism overlapping ``band``
    (metres above the storey's floor); cell (r, c) has centre origin + (c+.5, r+.5) res."""
    floor = house.storeys[storey][0]
    z = house.primitives.z
    ks = np.flatnonzero((z[:, 0] < floor + band[1]) & (z[:, 1] > floor + band[0]))
    return _centres_inside(house, ks, origin, shape, res)


def category_distance(house: House, storey: int, category: int, origin, shape,
                      res: float) -> np.ndarray:
    """Return (Gy, Gx) metres from each cell centre to the nearest cell covered by an
    instance of ``category`` on ``storey`` (inf if there is none).

    Args:
        house: the house.
        storey: the storey whose instances count.
        category: the ``torchnav.categories`` id.
        origin: world (x, y) of the grid's corner, metres.
        shape: (Gy, Gx) of the grid.
        res: cell size, metres (cell (r, c) has centre origin + (c+.5, r+.5) res).
    """
    p = house.primitives
    ids = {o.instance_id for o in house.objects if o.storey == storey and o.semantic == category}
    ks = np.flatnonzero(np.isin(p.instance, list(ids)))
    inside = _centres_inside(house, ks, origin, shape, res)
    if not inside.any():
        return np.full(shape, np.inf)
    return ndimage.distance_transform_edt(~inside) * res


def obstacle_iou(mapped: np.ndarray, truth: np.ndarray, seen: np.ndarray,
                 tolerance: int = 1) -> float:
    """Return the IoU of two obstacle masks over ``seen`` cells, matching cells up to
    ``tolerance`` cells apart (see the module doc)."""
    a, b = mapped & seen, truth & seen
    if tolerance == 0:
        return float((a & b).sum()) / max(float((a | b).sum()), 1.0)
    k = np.ones((2 * tolerance + 1,) * 2, bool)
    tp = (a & ndimage.binary_dilation(truth, k)).sum()
    fp = a.sum() - tp
    fn = (b & ~ndimage.binary_dilation(a, k)).sum()
    return float(tp) / max(float(tp + fp + fn), 1.0)
