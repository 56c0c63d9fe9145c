"""Batched exact column renderer of vertical-prism scenes (pure torch, any device).

Every pixel ray of one image column shares a vertical plane, so the renderer first
intersects one 2-D ray per column with every prism footprint, giving an entry/exit
interval per prism. A prism whose side face covers the column's whole view cone at
its entry distance (a wall between floor and ceiling) occludes everything behind it;
of the prisms in front of the nearest such occluder, the ``K`` nearest by entry
distance are kept. Each pixel then intersects its own 3-D ray with those ``K``
intervals and the prisms' height ranges and keeps the nearest hit. The result is
composited first for all columns; the rare columns with more candidates get further
passes of ``K`` until every candidate is seen, so the result is exact for the scene
model.

>>> import torch
>>> from torchnav.sim.house import generate_house
>>> from torchnav.sim.scene_batch import SceneBatch
>>> sb = SceneBatch.empty(1, 64, torch.device("cpu")).write(torch.tensor([0]),
...                                                          [generate_house(3)])
>>> out = render(sb, torch.tensor([[2.0, 2.0, 0.0]]), torch.tensor([0.88]),
...              torch.tensor([0]), Camera())
>>> out["rgb"].shape, out["depth"].shape
(torch.Size([1, 120, 160, 3]), torch.Size([1, 120, 160, 1]))
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from torchnav.categories import BACKGROUND
from torchnav.sim.camera import Camera
from torchnav.sim.scene import CYLINDER, FABRIC, PLANKS, STRIPES, TILES
from torchnav.sim.scene_batch import PAD, SceneBatch

INF = float("inf")
_EPS = 1e-6
DEPTH_OUT_OF_RANGE = ("clip", "zero")


@dataclass(frozen=True)
class RenderSettings:
    """Renderer options: candidates per column, chunking, out-of-range depth."""

    candidates: int = 8
    max_chunk_elements: int = 1 << 23
    depth_out_of_range: str = "clip"  # Habitat clips depth to [min_depth, max_depth]

    def __post_init__(self) -> None:
        if self.candidates < 1:
            raise ValueError(f"candidates={self.candidates} must be >= 1")
        if self.depth_out_of_range not in DEPTH_OUT_OF_RANGE:
            raise ValueError(f"depth_out_of_range={self.depth_out_of_range!r}; "
                             f"allowed: {list(DEPTH_OUT_OF_RANGE)}")


def _column_rays(pose: torch.Tensor, camera: Camera):
    """Return per-column unit directions (B, W) and the z-depth factor (W,)."""
    f = camera.focal
    du = camera.column_offsets(pose.device, torch.float64)
    ang = pose[:, 2:3].double() - torch.atan(du / f)[None]
    cos_col = (f / torch.sqrt(f * f + du * du)).float()
    return torch.cos(ang).float(), torch.sin(ang).float(), cos_col


def _slopes(camera: Camera, device) -> torch.Tensor:
    """Return (H, W) rise per horizontal metre of every pixel ray."""
    f = camera.focal
    du = camera.column_offsets(device, torch.float64)
    dv = camera.row_offsets(device, torch.float64)
    return (dv[:, None] / torch.sqrt(f * f + du * du)[None, :]).float()


def footprint_intervals(sb: SceneBatch, ox, oy, dx, dy):
    """Return t_in, t_out (B, W, P) of each column ray vs each footprint and entry normals."""
    cx, cy = sb.box[..., 0][:, None], sb.box[..., 1][:, None]
    hx, hy = sb.box[..., 2][:, None], sb.box[..., 3][:, None]
    ox, oy = ox[:, None, None], oy[:, None, None]
    dx, dy = dx[..., None], dy[..., None]
    sdx = torch.where(dx.abs() < 1e-12, torch.full_like(dx, 1e-12), dx)
    sdy = torch.where(dy.abs() < 1e-12, torch.full_like(dy, 1e-12), dy)
    ix, iy = 1.0 / sdx, 1.0 / sdy
    ax, bx = (cx - hx - ox) * ix, (cx + hx - ox) * ix
    ay, by = (cy - hy - oy) * iy, (cy + hy - oy) * iy
    txn, txf = torch.minimum(ax, bx), torch.maximum(ax, bx)
    tyn, tyf = torch.minimum(ay, by), torch.maximum(ay, by)
    b_in, b_out = torch.maximum(txn, tyn), torch.minimum(txf, tyf)
    xface = txn > tyn
    bnx = torch.where(xface, -torch.sign(sdx), torch.zeros_like(b_in))
    bny = torch.where(xface, torch.zeros_like(b_in), -torch.sign(sdy))
    # cylinders
    px, py = ox - cx, oy - cy
    b = px * dx + py * dy
    disc = b * b - (px * px + py * py - hx * hx)
    root = torch.sqrt(disc.clamp_min(0.0))
    c_in, c_out = -b - root, -b + root
    cnx, cny = (px + c_in * dx) / hx, (py + c_in * dy) / hx
    cyl = (sb.kind == CYLINDER)[:, None]
    t_in = torch.where(cyl, c_in, b_in)
    t_out = torch.where(cyl, c_out, b_out)
    hit = torch.where(cyl, disc > 0, b_in <= b_out) & (t_out > _EPS) & (sb.kind != PAD)[:, None]
    return t_in, t_out, hit, torch.where(cyl, cnx, bnx), torch.where(cyl, cny, bny)


def _hole_columns(sb: SceneBatch, ox, oy, dx, dy) -> torch.Tensor:
    """Return (B, W) True where a column ray crosses a stairwell opening."""
    h = sb.holes
    ox, oy = ox[:, None, None], oy[:, None, None]
    sdx = torch.where(dx.abs() < 1e-12, torch.full_like(dx, 1e-12), dx)[..., None]
    sdy = torch.where(dy.abs() < 1e-12, torch.full_like(dy, 1e-12), dy)[..., None]
    ax, bx = (h[..., 0][:, None] - ox) / sdx, (h[..., 2][:, None] - ox) / sdx
    ay, by = (h[..., 1][:, None] - oy) / sdy, (h[..., 3][:, None] - oy) / sdy
    t_in = torch.maximum(torch.minimum(ax, bx), torch.minimum(ay, by))
    t_out = torch.minimum(torch.maximum(ax, bx), torch.maximum(ay, by))
    valid = (h[..., 0] < h[..., 2])[:, None]
    return (valid & (t_in <= t_out) & (t_out > 0)).any(-1)


def column_candidates(sb: SceneBatch, pose, cam_z, storey, camera: Camera):
    """Return per-column footprint intervals and the candidate mask; see the module doc."""
    dx, dy = _column_rays(pose, camera)[:2]
    ox, oy = pose[:, 0].float(), pose[:, 1].float()
    t_in, t_out, hit, nx, ny = footprint_intervals(sb, ox, oy, dx, dy)
    slopes = _slopes(camera, pose.device)
    s_top, s_bottom = slopes[0][None, :, None], slopes[-1][None, :, None]
    sz = sb.storey_z.gather(1, storey.view(-1, 1, 1).expand(-1, 1, 2))[:, 0]
    holes = _hole_columns(sb, ox, oy, dx, dy)
    lo = torch.where(holes, sb.building_z[:, :1], sz[:, :1])[..., None]
    hi = torch.where(holes, sb.building_z[:, 1:], sz[:, 1:])[..., None]
    h = cam_z.float()[:, None, None]
    z0, z1 = sb.z[..., 0][:, None], sb.z[..., 1][:, None]
    cone_lo = torch.maximum(h + s_bottom * t_in, lo)
    cone_hi = torch.minimum(h + s_top * t_in, hi)
    occluder = hit & (t_in > _EPS) & (z0 <= cone_lo) & (z1 >= cone_hi)
    t_occ = torch.where(occluder, t_in, torch.full_like(t_in, INF)).amin(-1, keepdim=True)
    cand = hit & (t_in <= t_occ)
    key = torch.where(cand, t_in, torch.full_like(t_in, INF))
    return dict(key=key, t_out=t_out, nx=nx, ny=ny, dx=dx, dy=dy)


def composite(t_in, t_out, z0, z1, cam_z, inv_slope):
    """Return per-pixel nearest hit distance (N, H), candidate index and cap flag.

    Candidates are (N, K) per column, ``cam_z`` (N,) and ``inv_slope`` (N, H); a pixel's
    ray meets candidate k at ``max(t_in, a)`` if that is within ``min(t_out, b)``, where
    [a, b] is the range of horizontal distance over which the ray's height is in [z0, z1].
    The loop over K keeps one (N, H) running minimum, which compiles to one fused,
    vectorised kernel; ties go to the lowest k.
    """
    best = torch.full_like(inv_slope, INF)
    kidx = torch.zeros_like(inv_slope, dtype=torch.int64)
    cap = torch.zeros_like(inv_slope, dtype=torch.bool)
    dz0, dz1 = z0 - cam_z[:, None], z1 - cam_z[:, None]
    for k in range(t_in.shape[1]):
        ta, tb = dz0[:, k, None] * inv_slope, dz1[:, k, None] * inv_slope
        a, b = torch.minimum(ta, tb), torch.maximum(ta, tb)
        t0 = t_in[:, k, None]
        enter = torch.maximum(t0, a)
        ok = (enter <= torch.minimum(t_out[:, k, None], b)) & (enter > _EPS) & (enter < best)
        best = torch.where(ok, enter, best)
        kidx = torch.where(ok, k, kidx)
        cap = torch.where(ok, a > t0, cap)
    return best, kidx, cap


def _pixels(sb: SceneBatch, cols, idx, cand, cam_z, inv_slope, composite_fn):
    """Composite candidate prisms ``idx`` (N, K) of columns ``cols`` = (b, w) index pairs."""
    b, w = cols
    key = cand["key"][b, w].gather(1, idx)
    t_out = torch.where(torch.isfinite(key), cand["t_out"][b, w].gather(1, idx),
                        torch.full_like(key, -INF))
    z0 = sb.z[..., 0][b].gather(1, idx)
    z1 = sb.z[..., 1][b].gather(1, idx)
    best, kidx, cap = composite_fn(key, t_out, z0, z1, cam_z[b], inv_slope[w])
    prim = idx.gather(1, kidx)
    nx = cand["nx"][b, w].gather(1, prim)
    ny = cand["ny"][b, w].gather(1, prim)
    return best, prim, cap, nx, ny


def _hash(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    return torch.frac(torch.sin(a * 12.9898 + b * 78.233) * 43758.5453).abs()


def _pattern(tex, u, v, scale):
    """Procedural texture brightness factor in about [0.6, 1.15]."""
    su, sv = u / scale, v / scale
    fu, fv = torch.frac(su).abs(), torch.frac(sv).abs()
    cu, cv = torch.floor(su), torch.floor(sv)
    planks = torch.where(fu < 0.04, 0.65, 0.85 + 0.3 * _hash(cu, torch.floor(sv * 0.25)))
    tiles = torch.where((fu < 0.04) | (fv < 0.04), 0.7, 0.95 + 0.1 * _hash(cu, cv))
    fabric = 0.92 + 0.08 * torch.sin(su * 40.0) * torch.sin(sv * 40.0)
    stripes = torch.where(fu < 0.5, 1.0, 0.88)
    out = torch.ones_like(u)
    out = torch.where(tex == PLANKS, planks, out)
    out = torch.where(tex == TILES, tiles, out)
    out = torch.where(tex == FABRIC, fabric, out)
    return torch.where(tex == STRIPES, stripes, out)


_LIGHT = (0.45, 0.3)


def _shade(sb: SceneBatch, prim, cap, top, nx, ny, x, y, z):
    """Return (B, 3, H, W) colours in [0, 1] from base colour, texture and lighting."""
    bsz = prim.shape[0]
    flat = prim.reshape(bsz, -1)
    color = sb.color.gather(1, flat[..., None].expand(-1, -1, 3)).view(*prim.shape, 3)
    tex = sb.texture.gather(1, flat).view(prim.shape)
    scale = sb.texture_scale.gather(1, flat).view(prim.shape)
    u = torch.where(cap, x, x * -ny + y * nx)
    v = torch.where(cap, y, z)
    lambert = 0.62 + 0.3 * (nx * _LIGHT[0] + ny * _LIGHT[1]).clamp_min(0.0)
    shade = torch.where(cap, torch.where(top, torch.ones_like(u), torch.full_like(u, 0.72)),
                        lambert) * _pattern(tex, u, v, scale)
    return (color * shade[..., None]).clamp(0, 1).permute(0, 3, 1, 2)


def _first_pass(sb, pose, cam_z, storey, camera, k, composite_fn):
    """Candidates of every column and the composite of each column's K nearest."""
    cand = column_candidates(sb, pose, cam_z, storey, camera)
    bsz, width, num = cand["key"].shape
    inv_slope = (1.0 / _slopes(camera, pose.device)).t().contiguous()  # (W, H)
    count = torch.isfinite(cand["key"]).sum(-1).view(-1)
    idx = torch.topk(cand["key"], k, dim=-1, largest=False, sorted=True).indices
    b = torch.arange(bsz, device=pose.device).repeat_interleave(width)
    w = torch.arange(width, device=pose.device).repeat(bsz)
    idx = idx.view(-1, k)
    pix = _pixels(sb, (b, w), idx, cand, cam_z, inv_slope, composite_fn)
    return cand, count, idx, pix


def _overflow(sb, cand, count, first, pix, cam_z, camera, k):
    """Composite, K at a time, the candidates beyond the K nearest of crowded columns."""
    over = torch.nonzero(count > k).view(-1)
    if not over.numel():
        return pix
    bsz, width, _ = cand["key"].shape
    inv_slope = (1.0 / _slopes(camera, cam_z.device)).t().contiguous()
    ob, ow = over // width, over % width
    rest = cand["key"][ob, ow].scatter(1, first[over], INF)  # exclude the first pass's K
    order = torch.sort(rest, dim=-1).indices
    pix = [x.clone() for x in pix]
    for start in range(0, int(count.max()) - k, k):
        r = _pixels(sb, (ob, ow), order[:, start:start + k], cand, cam_z, inv_slope, composite)
        better = r[0] < pix[0][over]
        for cur, new in zip(pix, r, strict=True):
            cur[over] = torch.where(better, new, cur[over])
    return pix


def _finish(sb, pose, cam_z, cand, pix, camera, depth_mode):
    """Per-pixel colour, depth and labels from the chosen hits."""
    bsz, width, _ = cand["key"].shape
    slopes = _slopes(camera, pose.device)
    best, prim, cap, nx, ny = (x.view(bsz, width, -1).transpose(1, 2) for x in pix)
    hitmask = torch.isfinite(best)
    t = torch.where(hitmask, best, torch.zeros_like(best))
    dx, dy = cand["dx"][:, None], cand["dy"][:, None]
    x = pose[:, 0, None, None].float() + t * dx
    y = pose[:, 1, None, None].float() + t * dy
    z = cam_z[:, None, None] + t * slopes
    top = (slopes < 0).expand_as(cap)
    rgb = _shade(sb, prim, cap, top, nx, ny, x, y, z)
    cos_col = _column_rays(pose[:1], camera)[2]
    depth = torch.where(hitmask, best * cos_col, torch.full_like(best, INF))
    if depth_mode == "clip":
        depth = depth.clamp(camera.min_depth, camera.max_depth)
    else:
        depth = torch.where((depth < camera.min_depth) | (depth > camera.max_depth),
                            torch.zeros_like(depth), depth)
    flat = prim.reshape(bsz, -1)
    sem = sb.semantic.gather(1, flat).view(prim.shape)
    inst = sb.instance.gather(1, flat).view(prim.shape)
    return dict(
        rgb=(rgb * 255.0 + 0.5).to(torch.uint8).permute(0, 2, 3, 1),
        depth=depth[..., None],
        semantic_gt=torch.where(hitmask, sem, torch.full_like(sem, BACKGROUND)),
        instance_gt=torch.where(hitmask, inst, torch.zeros_like(inst)),
        hit_distance=torch.where(hitmask, best, torch.full_like(best, INF)),
    )


class Renderer:
    """Renders RGB-D and ground-truth labels of a :class:`SceneBatch` (optionally compiled).

    ``pose`` (B, 3) x, y, yaw; ``cam_z`` (B,) camera height in world z; ``storey`` (B,)
    the storey the camera is on. Returns rgb (B, H, W, 3) uint8, depth (B, H, W, 1)
    metres, semantic_gt / instance_gt (B, H, W) int64 and hit_distance (B, H, W), the
    horizontal distance to each hit (inf where none).
    """

    def __init__(self, camera: Camera = Camera(), settings: RenderSettings = RenderSettings(),
                 compile: bool = False):
        self.camera, self.settings = camera, settings
        first, finish = _first_pass, _finish
        if compile:
            first = torch.compile(_first_pass, dynamic=False)
            finish = torch.compile(_finish, dynamic=False)
        self._first, self._finish = first, finish

    def __call__(self, sb: SceneBatch, pose: torch.Tensor, cam_z: torch.Tensor,
                 storey: torch.Tensor) -> dict[str, torch.Tensor]:
        cam, st = self.camera, self.settings
        k = min(st.candidates, sb.capacity)
        chunk = max(1, st.max_chunk_elements // (k * cam.width * cam.height))
        parts = []
        for i in range(0, pose.shape[0], chunk):
            sub = _slice(sb, i, i + chunk)
            p, z, s = pose[i:i + chunk].float(), cam_z[i:i + chunk].float(), storey[i:i + chunk]
            cand, count, first, pix = self._first(sub, p, z, s, cam, k, composite)
            pix = _overflow(sub, cand, count, first, pix, z, cam, k)
            parts.append(self._finish(sub, p, z, cand, pix, cam, st.depth_out_of_range))
        return {key: torch.cat([p[key] for p in parts]) for key in parts[0]}


def render(sb: SceneBatch, pose: torch.Tensor, cam_z: torch.Tensor, storey: torch.Tensor,
           camera: Camera = Camera(), settings: RenderSettings = RenderSettings()
           ) -> dict[str, torch.Tensor]:
    """Render once, eagerly; see :class:`Renderer`."""
    return Renderer(camera, settings)(sb, pose, cam_z, storey)


def _slice(sb: SceneBatch, a: int, b: int) -> SceneBatch:
    return SceneBatch(*(getattr(sb, f)[a:b] for f in sb.__dataclass_fields__))
