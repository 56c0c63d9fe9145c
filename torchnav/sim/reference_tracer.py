"""A slow, obviously-correct reference ray tracer for the prism scene (float64 numpy).

This module exists to check the fast renderer against: it casts one ray per pixel,
tests it against every prism with the textbook formulas and keeps the nearest hit.
It uses no acceleration structure, no batching over pixels and no torch.

Ray model (see :mod:`torchnav.sim.camera`): pixel (u, v) has centre offsets
``du = u + 0.5 - W/2`` and ``dv = H/2 - (v + 0.5)``; its ray starts at
``(x, y, camera_z)`` with direction ``(cos a, sin a, s)`` where
``a = yaw - atan(du / f)`` and ``s = dv / hypot(f, du)``. The horizontal part of the
direction is a unit vector, so the ray parameter ``t`` is horizontal distance, and the
z-depth of a hit is ``t * f / hypot(f, du)``.

Ray against a vertical prism: the ray is inside the 2-D footprint for ``t`` in
``[t_in, t_out]`` (slab method for a box, circle intersection for a cylinder) and inside
the height range for ``t`` in ``[a, b]`` (from ``z(t) = camera_z + s * t``). It hits at
``max(t_in, a)`` when that is ``<= min(t_out, b)`` and ``> 0``. All sets are closed, so
a ray grazing a face counts as a hit; a direction component that is exactly zero makes
the matching slab "everything" or "nothing" depending on where the origin lies. A prism
that contains the camera is not seen (its entry point is behind the camera).

No depth clipping is applied: ``depth`` is the raw geometric z-depth (``np.inf`` on a
miss), independent of the camera's ``min_depth`` / ``max_depth``.

>>> from torchnav.sim.camera import Camera
>>> from torchnav.sim.scene import PrimitiveList
>>> b = PrimitiveList()
>>> b.box((3.5, 0.0), (0.5, 2.0), (0.0, 2.0), color=(0.5, 0.5, 0.5), semantic=3, instance=7)
0
>>> cam = Camera(width=8, height=6)
>>> out = trace_reference(b.build(), (0.0, 0.0, 0.0), 1.0, cam)
>>> round(float(out["depth"][3, 4]), 9), int(out["semantic"][3, 4]), int(out["instance"][3, 4])
(3.0, 3, 7)
>>> int(out["primitive"][3, 4]), bool(out["ambiguous"][3, 4])
(0, False)
"""

from __future__ import annotations

import math

import numpy as np

from torchnav.categories import BACKGROUND
from torchnav.sim.camera import Camera
from torchnav.sim.scene import BOX, CYLINDER, Primitives

TIE_TOLERANCE = 1e-4  # metres of horizontal ray parameter


def _slab(o: float, d: float, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the closed interval of ``t`` with ``lo <= o + d * t <= hi`` (per prism).

    An empty interval is returned as ``(inf, -inf)``; ``d == 0`` gives ``(-inf, inf)``
    where ``lo <= o <= hi`` and the empty interval elsewhere.
    """
    if d == 0.0:
        inside = (lo <= o) & (o <= hi)
        t_in = np.where(inside, -np.inf, np.inf)
        t_out = np.where(inside, np.inf, -np.inf)
        return t_in, t_out
    t1 = (lo - o) / d
    t2 = (hi - o) / d
    return np.minimum(t1, t2), np.maximum(t1, t2)


def _circle(ox: float, oy: float, dx: float, dy: float, cx: np.ndarray, cy: np.ndarray,
            r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return the closed interval of ``t`` with ``|o + d t - c| <= r`` (per circle)."""
    qa = dx * dx + dy * dy
    px = ox - cx
    py = oy - cy
    c0 = px * px + py * py - r * r
    if qa == 0.0:  # vertical ray: inside the disc for all t or never
        inside = c0 <= 0.0
        return np.where(inside, -np.inf, np.inf), np.where(inside, np.inf, -np.inf)
    qb = dx * px + dy * py  # half of the linear coefficient
    disc = qb * qb - qa * c0
    ok = disc >= 0.0
    root = np.sqrt(np.where(ok, disc, 0.0))
    t_in = np.where(ok, (-qb - root) / qa, np.inf)
    t_out = np.where(ok, (-qb + root) / qa, -np.inf)
    return t_in, t_out


def intersect_ray(prims: Primitives, origin: tuple[float, float, float],
                  direction: tuple[float, float, float]) -> np.ndarray:
    """Return the (P,) ray parameter of the first hit of one ray on every prism.

    The ray is ``origin + t * direction``; entries are ``np.inf`` where a prism is
    missed. With a unit horizontal direction, ``t`` is horizontal distance.
    """
    ox, oy, oz = (float(c) for c in origin)
    dx, dy, dz = (float(c) for c in direction)
    p = prims.num
    t_in = np.full(p, np.inf)
    t_out = np.full(p, -np.inf)

    box = prims.kind == BOX
    if box.any():
        cx, cy = prims.center[box, 0], prims.center[box, 1]
        hx, hy = prims.half[box, 0], prims.half[box, 1]
        xin, xout = _slab(ox, dx, cx - hx, cx + hx)
        yin, yout = _slab(oy, dy, cy - hy, cy + hy)
        t_in[box] = np.maximum(xin, yin)
        t_out[box] = np.minimum(xout, yout)

    cyl = prims.kind == CYLINDER
    if cyl.any():
        cin, cout = _circle(ox, oy, dx, dy, prims.center[cyl, 0], prims.center[cyl, 1],
                            prims.half[cyl, 0])
        t_in[cyl] = cin
        t_out[cyl] = cout

    za, zb = _slab(oz, dz, prims.z[:, 0], prims.z[:, 1])
    t_hit = np.maximum(t_in, za)
    t_end = np.minimum(t_out, zb)
    hit = (t_hit <= t_end) & (t_hit > 0.0)
    return np.where(hit, t_hit, np.inf)


def pixel_ray(pose: tuple[float, float, float], camera: Camera, u: int,
              v: int) -> tuple[tuple[float, float, float], float]:
    """Return the direction ``(cos a, sin a, s)`` of pixel (u, v) and its depth scale.

    The depth scale ``f / hypot(f, du)`` turns horizontal distance into z-depth.
    """
    f = camera.focal
    du = u + 0.5 - camera.width / 2
    dv = camera.height / 2 - (v + 0.5)
    n = math.hypot(f, du)
    a = float(pose[2]) - math.atan(du / f)
    return (math.cos(a), math.sin(a), dv / n), f / n


def trace_reference(prims: Primitives, pose: tuple[float, float, float], camera_z: float,
                    camera: Camera, tie_tol: float = TIE_TOLERANCE) -> dict[str, np.ndarray]:
    """Render ground truth for one camera pose by per-pixel brute force.

    ``pose`` is ``(x, y, yaw)`` (yaw counter-clockwise from +x, radians) and
    ``camera_z`` the camera height. Returns a dict of (H, W) numpy arrays:

    * ``depth`` float64: z-depth of the nearest hit in metres, ``np.inf`` on a miss;
    * ``semantic`` int64: the hit prism's semantic id, ``BACKGROUND`` on a miss;
    * ``instance`` int64: the hit prism's instance id, 0 on a miss;
    * ``primitive`` int64: index of the hit prism (lowest index among exact ties), -1
      on a miss;
    * ``ambiguous`` bool: a prism with a different (semantic, instance) pair is hit
      within ``tie_tol`` (horizontal ray parameter) of the nearest hit, so the label
      is undefined there (shared faces and edges).

    >>> from torchnav.sim.camera import Camera
    >>> from torchnav.sim.scene import PrimitiveList
    >>> b = PrimitiveList()
    >>> b.box((3.5, 0.0), (0.5, 5.0), (-5.0, 5.0), color=(1.0, 1.0, 1.0))
    0
    >>> out = trace_reference(b.build(), (0.0, 0.0, 0.0), 0.88, Camera(width=40, height=30))
    >>> [round(float(d), 9) for d in out["depth"][15, 19:21]]
    [3.0, 3.0]
    """
    h, w = camera.height, camera.width
    depth = np.full((h, w), np.inf)
    semantic = np.full((h, w), BACKGROUND, dtype=np.int64)
    instance = np.zeros((h, w), dtype=np.int64)
    primitive = np.full((h, w), -1, dtype=np.int64)
    ambiguous = np.zeros((h, w), dtype=bool)
    if prims.num == 0:
        return dict(depth=depth, semantic=semantic, instance=instance, primitive=primitive,
                    ambiguous=ambiguous)

    origin = (float(pose[0]), float(pose[1]), float(camera_z))
    sem_all = np.asarray(prims.semantic, dtype=np.int64)
    inst_all = np.asarray(prims.instance, dtype=np.int64)
    for v in range(h):
        for u in range(w):
            direction, scale = pixel_ray(pose, camera, u, v)
            t = intersect_ray(prims, origin, direction)
            i = int(np.argmin(t))
            t0 = t[i]
            if not np.isfinite(t0):
                continue
            depth[v, u] = t0 * scale
            semantic[v, u] = sem_all[i]
            instance[v, u] = inst_all[i]
            primitive[v, u] = i
            other = (sem_all != sem_all[i]) | (inst_all != inst_all[i])
            ambiguous[v, u] = bool(np.any(other & (t - t0 <= tie_tol)))
    return dict(depth=depth, semantic=semantic, instance=instance, primitive=primitive,
                ambiguous=ambiguous)
