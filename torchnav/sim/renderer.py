"""Batched exact column renderer of vertical-prism scenes (pure torch, any device).

Prisms outside the view wedge are dropped first. Every pixel ray of one image column
shares a vertical plane, so the renderer then intersects one 2-D ray per column with
every prism footprint, giving an entry/exit
interval per prism. A prism whose side face covers the column's whole view cone at
its entry distance (a wall between floor and ceiling) occludes everything behind it;
of the prisms in front of the nearest such occluder, the ``K`` nearest by entry
distance are kept. Each pixel then intersects its own 3-D ray with those ``K``
intervals and the prisms' height ranges and keeps the nearest hit. The rare columns
with more than ``K`` candidates get further passes of ``K`` until every candidate is
seen, so the result is exact for the scene model.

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

import math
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
    """Renderer options: candidates per column in the first pass, pixels per pass (small
    passes stay in cache: 8 envs at 160x120 or 1 at 640x480 render fastest per frame
    here), out-of-range depth."""

    candidates: int = 8
    pixels_per_pass: int = 8 * 160 * 120
    depth_out_of_range: str = "clip"  # Habitat clips depth to [min_depth, max_depth]

    def __post_init__(self) -> None:
        if self.candidates < 1 or self.pixels_per_pass < 1:
            raise ValueError(f"candidates={self.candidates}, pixels_per_pass="
                             f"{self.pixels_per_pass}: both must be >= 1")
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


def _slab(x0, y0, x1, y1, ox, oy, dx, dy):
    """2-D slab test of rays (origin ox, oy; direction dx, dy) against axis-aligned
    rectangles; returns entry and exit distances and whether entry is on an x face."""
    sdx = torch.where(dx.abs() < 1e-12, torch.full_like(dx, 1e-12), dx)
    sdy = torch.where(dy.abs() < 1e-12, torch.full_like(dy, 1e-12), dy)
    ix, iy = 1.0 / sdx, 1.0 / sdy
    ax, bx = (x0 - ox) * ix, (x1 - ox) * ix
    ay, by = (y0 - oy) * iy, (y1 - oy) * iy
    txn, txf = torch.minimum(ax, bx), torch.maximum(ax, bx)
    tyn, tyf = torch.minimum(ay, by), torch.maximum(ay, by)
    return torch.maximum(txn, tyn), torch.minimum(txf, tyf), txn > tyn


def footprint_intervals(sb: SceneBatch, ox, oy, dx, dy):
    """Return t_in, t_out (B, W, P) of each column ray vs each footprint and entry normals."""
    cx, cy = sb.box[..., 0][:, None], sb.box[..., 1][:, None]
    hx, hy = sb.box[..., 2][:, None], sb.box[..., 3][:, None]
    ox, oy = ox[:, None, None], oy[:, None, None]
    dx, dy = dx[..., None], dy[..., None]
    b_in, b_out, xface = _slab(cx - hx, cy - hy, cx + hx, cy + hy, ox, oy, dx, dy)
    zero = torch.zeros_like(b_in)
    bnx = torch.where(xface, -torch.sign(dx).expand_as(b_in), zero)
    bny = torch.where(xface, zero, -torch.sign(dy).expand_as(b_in))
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
    h = sb.holes[:, None]  # (B, 1, MAX_HOLES, 4)
    t_in, t_out, _ = _slab(h[..., 0], h[..., 1], h[..., 2], h[..., 3], ox[:, None, None],
                           oy[:, None, None], dx[..., None], dy[..., None])
    valid = h[..., 0] < h[..., 2]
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
    """Return per-pixel nearest hit distance, candidate index and cap flag.

    Candidates carry K on dim 1: (B, K, W) for whole images with ``cam_z`` (B, 1, 1)
    and ``inv_slope`` (H, W), giving (B, H, W); or (N, K) for N single columns with
    ``cam_z`` (N, 1) and ``inv_slope`` (N, H), giving (N, H). A pixel's ray meets
    candidate k at ``max(t_in, a)`` if that is within ``min(t_out, b)``, where [a, b] is
    the range of horizontal distance over which the ray's height is in [z0, z1]. The
    loop over K keeps one running minimum, which compiles to one fused, vectorised
    kernel; ties go to the lowest k.
    """
    shape = torch.broadcast_shapes(t_in[:, 0].unsqueeze(1).shape, inv_slope.shape)
    best = torch.full(shape, INF, device=t_in.device)
    kidx = torch.zeros(shape, dtype=torch.int64, device=t_in.device)
    cap = torch.zeros(shape, dtype=torch.bool, device=t_in.device)
    dz0, dz1 = z0 - cam_z, z1 - cam_z
    for k in range(t_in.shape[1]):
        ta = dz0[:, k].unsqueeze(1) * inv_slope
        tb = dz1[:, k].unsqueeze(1) * inv_slope
        a, b = torch.minimum(ta, tb), torch.maximum(ta, tb)
        t0 = t_in[:, k].unsqueeze(1)
        enter = torch.maximum(t0, a)
        ok = (enter <= torch.minimum(t_out[:, k].unsqueeze(1), b)) & (enter > _EPS) & (
            enter < best)
        best = torch.where(ok, enter, best)
        kidx = torch.where(ok, k, kidx)
        cap = torch.where(ok, a > t0, cap)
    return best, kidx, cap


def _hash(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Cheap integer hash of two integer-valued float tensors, in [0, 1)."""
    h = (a.to(torch.int32) * 73856093) ^ (b.to(torch.int32) * 19349663)
    return (h & 1023).float() * (1.0 / 1024)


def _triangle(x: torch.Tensor) -> torch.Tensor:
    return (2.0 * torch.frac(x).abs() - 1.0).abs()


def _pattern(tex, u, v, scale):
    """Procedural texture brightness factor in about [0.6, 1.15]."""
    su, sv = u / scale, v / scale
    fu, fv = torch.frac(su).abs(), torch.frac(sv).abs()
    cu, cv = torch.floor(su), torch.floor(sv)
    planks = torch.where(fu < 0.04, 0.65, 0.85 + 0.3 * _hash(cu, torch.floor(sv * 0.25)))
    tiles = torch.where((fu < 0.04) | (fv < 0.04), 0.7, 0.95 + 0.1 * _hash(cu, cv))
    fabric = 0.9 + 0.1 * _triangle(su * 6.0) * _triangle(sv * 6.0)
    stripes = torch.where(fu < 0.5, 1.0, 0.88)
    out = torch.ones_like(u)
    out = torch.where(tex == PLANKS, planks, out)
    out = torch.where(tex == TILES, tiles, out)
    out = torch.where(tex == FABRIC, fabric, out)
    return torch.where(tex == STRIPES, stripes, out)


_LIGHT = (0.45, 0.3)


def _candidate_rows(sb: SceneBatch, cand, idx):
    """Gather (t_in, t_out, z0, z1) (B, W, K) of the candidates ``idx`` of every column."""
    key = cand["key"].gather(-1, idx)
    t_out = torch.where(torch.isfinite(key), cand["t_out"].gather(-1, idx), -INF)
    z0 = sb.z[..., 0][:, None].expand_as(cand["key"]).gather(-1, idx)
    z1 = sb.z[..., 1][:, None].expand_as(cand["key"]).gather(-1, idx)
    return key, t_out, z0, z1


def _first_pass(sb, pose, cam_z, storey, camera, k):
    """Candidates of every column and the K nearest of each, laid out (B, K, W)."""
    cand = column_candidates(sb, pose, cam_z, storey, camera)
    count = torch.isfinite(cand["key"]).sum(-1)  # (B, W)
    idx = torch.topk(cand["key"], k, dim=-1, largest=False, sorted=True).indices  # (B, W, K)
    rows = [x.transpose(1, 2).contiguous() for x in (
        *_candidate_rows(sb, cand, idx), idx, cand["nx"].gather(-1, idx),
        cand["ny"].gather(-1, idx))]
    return cand, count, idx, rows


def _select(kidx, idx_t, nx_t, ny_t):
    """Per-pixel prism index and entry normal of the chosen candidates (B, H, W)."""
    return idx_t.gather(1, kidx), nx_t.gather(1, kidx), ny_t.gather(1, kidx)


def _overflow(sb, cand, count, first, pix, cam_z, camera, k):
    """Composite, K at a time, the candidates beyond the K nearest of crowded columns."""
    ob, ow = torch.nonzero(count > k, as_tuple=True)
    if not ob.numel():
        return pix
    inv_slope = (1.0 / _slopes(camera, cam_z.device)).t()[ow]  # (Nc, H)
    keys = cand["key"][ob, ow]
    rest = keys.scatter(1, first[ob, ow], INF)  # exclude the first pass's K
    order = torch.sort(rest, dim=-1).indices
    t_all, z_all = cand["t_out"][ob, ow], sb.z[ob]
    nx_all, ny_all = cand["nx"][ob, ow], cand["ny"][ob, ow]
    pix = [x.clone() for x in pix]
    for start in range(0, int(count.max()) - k, k):
        sub = order[:, start:start + k]
        key = keys.gather(1, sub)
        t_out = torch.where(torch.isfinite(key), t_all.gather(1, sub), -INF)
        best, kidx, cap = composite(key, t_out, z_all[..., 0].gather(1, sub),
                                    z_all[..., 1].gather(1, sub), cam_z[ob][:, None], inv_slope)
        prim = sub.gather(1, kidx)
        new = [best, prim, cap, nx_all.gather(1, prim), ny_all.gather(1, prim)]
        better = best < pix[0][ob, :, ow]
        for cur, val in zip(pix, new, strict=True):
            cur[ob, :, ow] = torch.where(better, val, cur[ob, :, ow])
    return pix


def _finish(sb, pose, cam_z, cand, pix, camera, depth_mode):
    """Per-pixel colour, depth and labels (B, H, W) from the chosen hits."""
    bsz, _, num = cand["key"].shape
    slopes = _slopes(camera, pose.device)  # (H, W)
    best, prim, cap, nx, ny = pix
    hitmask = torch.isfinite(best)
    t = torch.where(hitmask, best, torch.zeros_like(best))
    x = pose[:, 0, None, None] + t * cand["dx"][:, None]
    y = pose[:, 1, None, None] + t * cand["dy"][:, None]
    z = cam_z[:, None, None] + t * slopes
    table = torch.cat([sb.color, sb.texture[..., None].float(), sb.texture_scale[..., None],
                       sb.semantic[..., None].float(), sb.instance[..., None].float()], -1)
    flat = (prim + torch.arange(bsz, device=prim.device)[:, None, None] * num).view(-1)
    attr = table.view(-1, 7)[flat].view(*prim.shape, 7)
    u = torch.where(cap, x, x * -ny + y * nx)
    v = torch.where(cap, y, z)
    lambert = 0.62 + 0.3 * (nx * _LIGHT[0] + ny * _LIGHT[1]).clamp_min(0.0)
    shade = torch.where(cap, torch.where(slopes < 0, 1.0, 0.72), lambert) * _pattern(
        attr[..., 3], u, v, attr[..., 4])
    rgb = (attr[..., :3] * shade[..., None]).clamp(0, 1) * 255.0 + 0.5
    cos_col = _column_rays(pose[:1], camera)[2]
    depth = torch.where(hitmask, best * cos_col, INF)
    if depth_mode == "clip":
        depth = depth.clamp(camera.min_depth, camera.max_depth)
    else:
        depth = torch.where((depth < camera.min_depth) | (depth > camera.max_depth), 0.0, depth)
    return dict(
        rgb=rgb.to(torch.uint8),
        depth=depth[..., None],
        semantic_gt=torch.where(hitmask, attr[..., 5].long(), BACKGROUND),
        instance_gt=torch.where(hitmask, attr[..., 6].long(), 0),
        hit_distance=torch.where(hitmask, best, INF),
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
        stages = (_first_pass, composite, _select, _finish)
        if compile:  # separate graphs, so each stage reads materialised inputs; the culled
            # prism count varies, so shapes may turn dynamic after the first recompile
            stages = tuple(torch.compile(f) for f in stages)
        self._first, self._composite, self._select, self._finish = stages

    def __call__(self, sb: SceneBatch, pose: torch.Tensor, cam_z: torch.Tensor,
                 storey: torch.Tensor) -> dict[str, torch.Tensor]:
        n = pose.shape[0]
        step = max(1, self.settings.pixels_per_pass // (self.camera.width * self.camera.height))
        if n <= step:
            return self._render(sb, pose.float(), cam_z.float(), storey)
        parts = [self._render(_rows(sb, i, i + step), pose[i:i + step].float(),
                              cam_z[i:i + step].float(), storey[i:i + step])
                 for i in range(0, n, step)]
        return {key: torch.cat([p[key] for p in parts]) for key in parts[0]}

    def _render(self, sb, pose, cam_z, storey):
        cam, st = self.camera, self.settings
        inv_slope = 1.0 / _slopes(cam, pose.device)  # (H, W)
        sb = visible_prims(sb, pose, cam)
        k = min(st.candidates, sb.capacity)
        cand, count, first, rows = self._first(sb, pose, cam_z, storey, cam, k)
        best, kidx, cap = self._composite(*rows[:4], cam_z[:, None, None], inv_slope)
        prim, nx, ny = self._select(kidx, *rows[4:])
        pix = _overflow(sb, cand, count, first, [best, prim, cap, nx, ny], cam_z, cam, k)
        return self._finish(sb, pose, cam_z, cand, pix, cam, st.depth_out_of_range)


def _rows(sb: SceneBatch, a: int, b: int) -> SceneBatch:
    return SceneBatch(*(getattr(sb, f)[a:b] for f in sb.__dataclass_fields__))


def render(sb: SceneBatch, pose: torch.Tensor, cam_z: torch.Tensor, storey: torch.Tensor,
           camera: Camera = Camera(), settings: RenderSettings = RenderSettings()
           ) -> dict[str, torch.Tensor]:
    """Render once, eagerly; see :class:`Renderer`."""
    return Renderer(camera, settings)(sb, pose, cam_z, storey)


_PRIM_FIELDS = ("box", "z", "kind", "color", "texture", "texture_scale", "semantic", "instance")


def visible_prims(sb: SceneBatch, pose: torch.Tensor, camera: Camera) -> SceneBatch:
    """Return the batch reduced to prisms whose bounding circle meets the view wedge.

    Exact: a culled prism cannot meet any column ray. The kept count is rounded up to
    one of a few sizes (an eighth, a quarter, half or all of the capacity) so compiled
    stages see few distinct shapes.
    """
    cap = sb.capacity
    v = sb.box[..., :2] - pose[:, None, :2]
    d = v.norm(dim=-1)
    r = sb.box[..., 2:].norm(dim=-1)
    ang = torch.atan2(v[..., 1], v[..., 0]) - pose[:, 2:3]
    delta = torch.atan2(torch.sin(ang), torch.cos(ang)).abs()
    half = math.atan((camera.width / 2) / camera.focal)
    spread = torch.asin((r / d.clamp_min(1e-6)).clamp(max=1.0))
    vis = ((d <= r + 1e-3) | (delta <= half + spread + 1e-3)) & (sb.kind != PAD)
    need = int(vis.sum(1).max())
    size = next(c for c in (cap // 8, cap // 4, cap // 2, cap) if c >= need and c >= 8)
    if size == cap:
        return sb
    order = torch.argsort((~vis).to(torch.int8), dim=1, stable=True)[:, :size]
    fields = {f: getattr(sb, f) for f in sb.__dataclass_fields__}
    for f in _PRIM_FIELDS:
        x = fields[f]
        idx = order.view(*order.shape, *([1] * (x.dim() - 2))).expand(-1, -1, *x.shape[2:])
        fields[f] = x.gather(1, idx)
    return SceneBatch(**fields)
