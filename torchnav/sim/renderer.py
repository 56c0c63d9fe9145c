"""Batched exact column renderer of vertical-prism scenes (pure torch, any device).

Every pixel ray of one image column shares a vertical plane, so the renderer
intersects one 2-D ray per column with prism footprints, giving an entry/exit interval
per prism. Columns are grouped in bands of adjacent columns, and each band only tests
the prisms whose bounding circle meets its wedge of rays. A prism whose side face
covers the column's whole view cone at its entry distance (a wall between floor and
ceiling) occludes everything behind it; the prisms hit in front of the nearest such
occluder are the column's candidates, and the first ``K`` of them in prism order are
kept. Each pixel then intersects its own 3-D ray with those ``K`` intervals and the
prisms' height ranges, keeps the nearest hit (ties: lowest prism index) and is shaded
in the same fused pass. The rare columns with more than ``K`` candidates are rendered
again from all their candidates, ``K`` at a time, and so are the columns of the rare
bands that see more prisms than the first pass holds (every band is padded to the
largest, so one crowded view would otherwise slow the whole batch): the result is
exact for the scene model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import torch
from torch._dynamo.eval_frame import _debug_get_cache_entry_list

from torchnav.categories import BACKGROUND
from torchnav.sim.camera import Camera
from torchnav.sim.scene import CYLINDER, FABRIC, PLANKS, STRIPES, TILES
from torchnav.sim.scene_batch import LABEL_LIMITS, PAD, SceneBatch

INF = float("inf")
_EPS = 1e-6
DEPTH_OUT_OF_RANGE = ("clip", "zero")
_LIGHT = (0.45, 0.3)
_TEXTURE_BASE = LABEL_LIMITS["texture"]
_LABEL_BASE = _TEXTURE_BASE * LABEL_LIMITS["semantic"]  # label = instance * 256 + ...
_ATTRIBUTES = 7  # carried through compositing: nx, ny, r, g, b, texture scale, label
_STAGE_NAMES = ("columns", "image", "crowded_columns", "column_chunk", "shade", "unpack_rgb",
                "prim_table", "band_visibility")
_BAND_SIZES = sorted({2 ** i for i in range(4, 31)} | {3 * 2 ** i for i in range(3, 30)})


@dataclass(frozen=True)
class RenderSettings:
    """Renderer options: candidates per column in the first pass, pixels per pass (larger
    batches are rendered in slices of whole envs), columns per culling band, prisms per
    band in the first pass (columns of bands that see more are re-rendered),
    out-of-range depth.

    The four sizes only split the work (the render is exact for any of them).

    Args:
        candidates: candidates kept per column in the first pass (K, >= 1); columns with
            more are re-rendered from all theirs, K at a time.
        pixels_per_pass: pixels rendered per pass (>= 1); a larger batch is rendered in
            slices of whole envs.
        band_columns: columns per culling band (>= 1; the largest divisor of the image
            width up to it is used).
        band_prisms: prisms per band in the first pass (>= 1); the columns of bands that
            see more are re-rendered.
        depth_out_of_range: ``"clip"`` clamps depth to the camera's [min_depth,
            max_depth] (Habitat); ``"zero"`` sets depth outside that range to 0.

    Examples:
        >>> RenderSettings(depth_out_of_range="zero").candidates
        8
        >>> RenderSettings(depth_out_of_range="nan")
        Traceback (most recent call last):
        ...
        ValueError: depth_out_of_range='nan'; allowed: ['clip', 'zero']
    """

    candidates: int = 8
    pixels_per_pass: int = 32 * 640 * 480
    band_columns: int = 16
    band_prisms: int = 32
    depth_out_of_range: str = "clip"  # Habitat clips depth to [min_depth, max_depth]

    def __post_init__(self) -> None:
        sizes = dict(candidates=self.candidates, pixels_per_pass=self.pixels_per_pass,
                     band_columns=self.band_columns, band_prisms=self.band_prisms)
        if min(sizes.values()) < 1:
            raise ValueError(", ".join(f"{k}={v}" for k, v in sizes.items()) +
                             ": all must be >= 1")
        if self.depth_out_of_range not in DEPTH_OUT_OF_RANGE:
            raise ValueError(f"depth_out_of_range={self.depth_out_of_range!r}; "
                             f"allowed: {list(DEPTH_OUT_OF_RANGE)}")


class Rays:
    """Per-camera constants: column angle offsets (W,) float64, z-depth factor (W,), and the
    rise per horizontal metre of every pixel ray and its inverse (H, W).

    Args:
        camera: the camera whose rays these are.
        device: device of the tensors.

    Attributes:
        angle: (W,) float64 ``atan(du / f)`` of every column (subtracted from the yaw).
        cos_col: (W,) z-depth per unit of horizontal distance, ``f / hypot(f, du)``.
        slopes: (H, W) rise per horizontal metre of every pixel's ray.
        inv_slope: (H, W) ``1 / slopes`` (no ray is level: H is even).

    Examples:
        >>> rays = Rays(Camera(width=160, height=120), "cpu")
        >>> rays.angle.shape, rays.slopes.shape
        (torch.Size([160]), torch.Size([120, 160]))
        >>> bool((rays.slopes[0] > 0).all() and (rays.slopes[-1] < 0).all())
        True
    """

    def __init__(self, camera: Camera, device) -> None:
        f = camera.focal
        du = camera.column_offsets(device, torch.float64)
        dv = camera.row_offsets(device, torch.float64)
        self.angle = torch.atan(du / f)
        self.cos_col = (f / torch.sqrt(f * f + du * du)).float()
        self.slopes = (dv[:, None] / torch.sqrt(f * f + du * du)[None, :]).float()
        self.inv_slope = 1.0 / self.slopes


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


def _footprints(prim, ox, oy, dx, dy, normals: bool):
    """Return t_in, t_out, hit (and entry normals nx, ny) of column rays vs footprints.

    ``prim`` (12, ...) columns of the prism table; all arguments broadcast together.
    """
    cx, cy, hx, hy, kind = (prim[i] for i in (0, 1, 2, 3, 6))
    b_in, b_out, xface = _slab(cx - hx, cy - hy, cx + hx, cy + hy, ox, oy, dx, dy)
    px, py = ox - cx, oy - cy
    b = px * dx + py * dy
    disc = b * b - (px * px + py * py - hx * hx)
    root = torch.sqrt(disc.clamp_min(0.0))
    c_in, c_out = -b - root, -b + root
    cyl = kind == CYLINDER
    t_in = torch.where(cyl, c_in, b_in)
    t_out = torch.where(cyl, c_out, b_out)
    hit = torch.where(cyl, disc > 0, b_in <= b_out) & (t_out > _EPS) & (kind != PAD)
    if not normals:
        return t_in, t_out, hit
    zero = torch.zeros_like(b_in)
    bnx = torch.where(xface, -torch.sign(dx).expand_as(b_in), zero)
    bny = torch.where(xface, zero, -torch.sign(dy).expand_as(b_in))
    cnx, cny = (px + c_in * dx) / hx, (py + c_in * dy) / hx
    return t_in, t_out, hit, torch.where(cyl, cnx, bnx), torch.where(cyl, cny, bny)


def _hole_columns(holes, ox, oy, dx, dy) -> torch.Tensor:
    """Return (B, W) True where a column ray crosses a stairwell opening."""
    h = holes[:, None]  # (B, 1, MAX_HOLES, 4)
    t_in, t_out, _ = _slab(h[..., 0], h[..., 1], h[..., 2], h[..., 3], ox[:, None, None],
                           oy[:, None, None], dx[..., None], dy[..., None])
    valid = h[..., 0] < h[..., 2]
    return (valid & (t_in <= t_out) & (t_out > 0)).any(-1)


def _candidate_fields(table, idx, valid, ox, oy, dx, dy, colour: bool):
    """Per-candidate rows for :func:`composite`: t_in, t_out, z0, z1, then the attributes
    nx, ny, r, g, b, texture scale, label (:func:`prim_table`), or without ``colour`` the
    label alone. ``table`` (N, 12, P), ``idx`` / ``valid`` (N, ...) candidates; rays
    broadcast with ``idx``."""
    rows = table.gather(2, idx.flatten(1)[:, None].expand(-1, table.shape[1], -1))
    rows = rows.view(idx.shape[0], -1, *idx.shape[1:]).unbind(1)  # 12 x (N, ...)
    t_in, t_out, _, *normal = _footprints(rows, ox, oy, dx, dy, normals=colour)
    return [torch.where(valid, t_in, INF), torch.where(valid, t_out, -INF), rows[4], rows[5],
            *([*normal, *rows[7:]] if colour else rows[11:])]


def _columns(band_table, holes, storey_z, building_z, pose, cam_z, storey, dx, dy, s_top,
             s_bottom, k: int, colour: bool):
    """Candidates of every column and the first ``k`` of each in prism order (B, K, W).

    ``band_table`` (B, 12, NB, Pb): the rows of the prisms each band of columns may see
    (:func:`band_prims`, in prism order). Work is laid out (B, NB, Pb, bw), columns
    innermost, so reductions over prisms vectorise across columns. Returns the candidate
    fields (F, B, K, W), the band-local candidate keys (B, NB, Pb, bw) (the prism's
    band index as float, Pb where not a candidate) and the (B, W) candidate count.
    ``dx``, ``dy`` (B, W) are the column ray directions (computed outside: compiled, the
    float64 cos / sin would be recomputed, unvectorised, for every prism); ``s_top``,
    ``s_bottom`` the rise per metre of the columns' top and bottom rays, broadcasting to
    (B, NB, 1, bw); ``colour``: carry the colour attributes (:func:`_candidate_fields`).
    """
    bsz, _, nb, num = band_table.shape
    ox, oy = pose[:, 0], pose[:, 1]
    prims = band_table[..., None].unbind(1)  # 12 x (B, NB, Pb, 1)
    t_in, _, hit = _footprints(prims, ox.view(-1, 1, 1, 1), oy.view(-1, 1, 1, 1),
                               dx.view(bsz, nb, 1, -1), dy.view(bsz, nb, 1, -1), normals=False)
    sz = torch.where((storey == 1)[:, None], storey_z[:, 1], storey_z[:, 0])  # no gather
    holes = _hole_columns(holes, ox, oy, dx, dy)
    lo = torch.where(holes, building_z[:, :1], sz[:, :1]).view(bsz, nb, 1, -1)
    hi = torch.where(holes, building_z[:, 1:], sz[:, 1:]).view(bsz, nb, 1, -1)
    h = cam_z.view(-1, 1, 1, 1)
    cone_lo = torch.maximum(h + s_bottom * t_in, lo)
    cone_hi = torch.minimum(h + s_top * t_in, hi)
    occluder = hit & (t_in > _EPS) & (prims[4] <= cone_lo) & (prims[5] >= cone_hi)
    t_occ = torch.where(occluder, t_in, torch.full_like(t_in, INF)).amin(2, keepdim=True)
    t_occ = t_occ.clamp_max(torch.finfo(torch.float32).max)  # so t_hit <= t_occ means a hit
    t_hit = torch.where(hit, t_in, INF)  # the one (B, NB, Pb, bw) array kept
    # candidates are extracted in prism order by float min-reductions (those vectorise,
    # bool masks do not); num where none is left
    p = torch.arange(num, device=pose.device, dtype=torch.float32)[:, None]
    prev = torch.full_like(t_occ, -1.0)
    idx = []
    for _ in range(k):
        prev = torch.where((p > prev) & (t_hit <= t_occ), p, float(num)).amin(2, keepdim=True)
        idx.append(prev)
    key = torch.where(t_hit <= t_occ, p, float(num))
    local = torch.cat(idx, 2).long()  # (B, NB, K, bw)
    # each candidate's row in the bands' table (not the scene's: no graph per capacity)
    slot = local.clamp_max(num - 1) + torch.arange(nb, device=pose.device)[:, None, None] * num
    valid = (local < num).transpose(1, 2).reshape(bsz, k, -1)
    fields = _candidate_fields(band_table.flatten(2), slot.transpose(1, 2).reshape(bsz, k, -1),
                               valid, ox[:, None, None], oy[:, None, None], dx[:, None],
                               dy[:, None], colour)
    count = (key < num).sum(2).view(bsz, -1)
    return torch.stack(fields), key, count  # contiguous fields vectorise


def composite(fields, cam_z, inv_slope, state=None):
    """Return per-pixel nearest hit distance, cap flag and the hit candidate's attributes.

    ``fields`` (see :func:`_candidate_fields`) carry K on dim 1: (B, K, W) for whole
    images with ``cam_z`` (B, 1, 1) and ``inv_slope`` (H, W), giving (B, H, W); or
    (N, K) for N single columns with ``cam_z`` (N, 1) and ``inv_slope`` (N, H), giving
    (N, H). A pixel's ray meets candidate k at ``max(t_in, a)`` if that is within
    ``min(t_out, b)``, where [a, b] is the range of horizontal distance over which the
    ray's height is in [z0, z1]. The loop over K keeps one running minimum; compiled, it
    selects attributes with ``where`` (a one-hot reduction: gathers compile to scalar
    code), so composite and shading fuse into one vectorised kernel; eager, it keeps the
    winning k and gathers once (fewer full-size ops). Ties go to the lowest k.
    ``state`` continues an earlier call's result (later candidates win only when strictly
    nearer).
    """
    t_in, t_out, z0, z1, *attrs = fields
    if state is None:
        state = blank_state(torch.broadcast_shapes(t_in[:, 0].unsqueeze(1).shape,
                                                   inv_slope.shape), t_in.device, len(attrs))
    best, cap, sel = state
    compiled = torch.compiler.is_compiling()
    kidx = torch.full(best.shape, -1, device=best.device)  # -1: kept from ``state``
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
        cap = torch.where(ok, a > t0, cap)
        if compiled:
            sel = [torch.where(ok, f[:, k].unsqueeze(1), s) for f, s in zip(attrs, sel,
                                                                           strict=True)]
        else:
            kidx = torch.where(ok, k, kidx)
    if not compiled:
        got, kidx = kidx >= 0, kidx.clamp_min(0)
        sel = [torch.where(got, f.gather(1, kidx), s) for f, s in zip(attrs, sel, strict=True)]
    return best, cap, sel


def blank_state(shape, device, attributes: int = _ATTRIBUTES) -> tuple:
    """:func:`composite`'s state before any candidate: no hit anywhere, for candidates
    carrying ``attributes`` attributes (the attributes are distinct tensors: aliased ones
    would be a different graph to dynamo)."""
    return (torch.full(shape, INF, device=device),
            torch.zeros(shape, dtype=torch.bool, device=device),
            [torch.zeros(shape, device=device) for _ in range(attributes)])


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



def _shade(best, cap, sel, px, py, cam_z, dx, dy, slopes, cos_col, camera: Camera,
           depth_mode: str):
    """Per-pixel depth, labels and (where ``sel`` carries the colour attributes) colour
    from :func:`composite`'s result (no hit: black)."""
    label = sel[-1]
    instance = torch.floor(label * (1.0 / _LABEL_BASE))  # exact: powers of two
    label = label - instance * _LABEL_BASE
    semantic = torch.floor(label * (1.0 / _TEXTURE_BASE))
    hitmask = torch.isfinite(best)
    out = {}
    if len(sel) == _ATTRIBUTES:
        nx, ny, r, g, b, scale, _ = sel
        tex = label - semantic * _TEXTURE_BASE
        lambert = 0.62 + 0.3 * (nx * _LIGHT[0] + ny * _LIGHT[1]).clamp_min(0.0)
        t = torch.where(hitmask, best, torch.zeros_like(best))
        x, y, z = px + t * dx, py + t * dy, cam_z + t * slopes
        u = torch.where(cap, x, x * -ny + y * nx)
        v = torch.where(cap, y, z)
        shade = torch.where(cap, torch.where(slopes < 0, 1.0, 0.72), lambert) * _pattern(
            tex, u, v, scale)
        rgb = [((c * shade).clamp(0, 1) * 255.0 + 0.5).to(torch.int32) for c in (r, g, b)]
        out["rgb"] = rgb[0] | (rgb[1] << 8) | (rgb[2] << 16)  # packed: no strided stores
    depth = torch.where(hitmask, best * cos_col, INF)
    if depth_mode == "clip":
        depth = depth.clamp(camera.min_depth, camera.max_depth)
    else:
        depth = torch.where((depth < camera.min_depth) | (depth > camera.max_depth), 0.0, depth)
    return dict(
        out,
        depth=depth[..., None],
        semantic_gt=torch.where(hitmask, semantic.long(), BACKGROUND),
        instance_gt=torch.where(hitmask, instance.long(), 0),
        hit_distance=best,
    )


def _image(fields, pose, cam_z, dx, dy, slopes, inv_slope, cos_col, camera, depth_mode):
    """Composite and shade whole images (B, H, W) from the (B, K, W) candidates."""
    best, cap, sel = composite(fields.unbind(), cam_z[:, None, None], inv_slope)
    return _shade(best, cap, sel, pose[:, 0, None, None], pose[:, 1, None, None],
                  cam_z[:, None, None], dx[:, None], dy[:, None], slopes, cos_col, camera,
                  depth_mode)


def _overflow_columns(key, bands, count, k: int):
    """Return the columns (b, w) with more than ``k`` candidates, their candidate count
    (N, 1) and their candidates' prism indices (N, Pb), candidates first in prism order."""
    ob, ow = torch.nonzero(count > k, as_tuple=True)
    band, col = ow // key.shape[3], ow % key.shape[3]
    order = torch.sort(key[ob, band, :, col], dim=1).values.long()
    order = bands[ob, band].gather(1, order.clamp_max(bands.shape[2] - 1))
    return ob, ow, count[ob, ow][:, None], order


def _crowded_columns(table, wide, eb, band, holes, storey_z, building_z, pose, cam_z, storey,
                     dx, dy, s_top, s_bottom, k: int, colour: bool):
    """:func:`_columns` for the bands ``(eb, band)`` that saw more prisms than the first
    pass held, one band per row, from their prisms ``wide`` (Nb, 1, width), in prism
    order. Compiled on its own, with a dynamic Nb (the number of crowded bands varies),
    width and capacity."""
    bsz, nb = pose.shape[0], s_top.shape[1]
    rows = table[eb]
    dx, dy = (d.view(bsz, nb, -1)[eb, band] for d in (dx, dy))
    return _columns(rows.gather(2, wide.expand(-1, rows.shape[1], -1))[:, :, None], holes[eb],
                    storey_z[eb], building_z[eb], pose[eb], cam_z[eb], storey[eb], dx, dy,
                    s_top[0, band, None], s_bottom[0, band, None], k, colour)


def _padded(idx: torch.Tensor, width: int) -> torch.Tensor:
    """(N, width) ``idx`` padded with its first column (the padding is masked out)."""
    return torch.cat([idx, idx[:, :1].expand(-1, width - idx.shape[1])], 1)


def _column_chunk(rows, idx, valid, px, py, cz, dx, dy, inv_slope, state):
    """Composite N single columns (N, H) with their candidates ``idx`` (N, <= K), carrying
    the attributes ``state`` carries."""
    colour = len(state[2]) == _ATTRIBUTES
    return composite(_candidate_fields(rows, idx, valid, px, py, dx, dy, colour), cz,
                     inv_slope, state)


class Renderer:
    """Renders RGB-D and ground-truth labels of a :class:`SceneBatch` (optionally compiled).

    ``pose`` (B, 3) x, y, yaw; ``cam_z`` (B,) camera height in world z; ``storey`` (B,)
    the storey the camera is on. Returns rgb (B, H, W, 3) uint8, depth (B, H, W, 1)
    metres, semantic_gt / instance_gt (B, H, W) int64 and hit_distance (B, H, W), the
    horizontal distance to each hit (inf where none); without ``rgb``, all but rgb
    (identical, and faster: no colour is carried or shaded). :func:`render` renders once
    with a fresh renderer.

    Args:
        camera: the camera rendered (image size, field of view, depth range).
        settings: the renderer's options.
        compile: if True, ``torch.compile`` the rendering stages (first calls compile).
        rgb: render the colour image (False: depth and labels only, as a sensor suite
            without a colour camera).

    Examples:
        >>> from torchnav.sim.house import generate_house
        >>> sb = SceneBatch.empty(1, 64, torch.device("cpu")).write(torch.tensor([0]),
        ...                                                          [generate_house(3)])
        >>> out = Renderer(Camera())(sb, torch.tensor([[2.0, 2.0, 0.0]]), torch.tensor([0.88]),
        ...                          torch.tensor([0]))
        >>> out["rgb"].shape, out["depth"].shape
        (torch.Size([1, 120, 160, 3]), torch.Size([1, 120, 160, 1]))
        >>> sorted(Renderer(rgb=False)(sb, torch.tensor([[2.0, 2.0, 0.0]]),
        ...                               torch.tensor([0.88]), torch.tensor([0])))
        ['depth', 'hit_distance', 'instance_gt', 'semantic_gt']
    """

    def __init__(self, camera: Camera = Camera(), settings: RenderSettings = RenderSettings(),
                 compile: bool = False, rgb: bool = True):
        self.camera, self.settings, self.rgb = camera, settings, rgb
        self._rays: dict[torch.device, Rays] = {}
        self._band_size: dict[int, int] = {}  # batch -> prisms per band, only grows
        stages = (_columns, _image, _crowded_columns, _column_chunk, _shade, _unpack_rgb,
                  prim_table, band_visibility)
        if compile:  # _columns static: dynamic shapes ran it 2x slower; its prisms per
            # band only grow and the scene capacity takes few classes (few recompiles).
            # _crowded_columns: static but for the number of crowded bands and the
            # capacity (20% faster than all dynamic). The re-rendered columns, of any
            # count and capacity: dynamic from the first call (one graph, not one per
            # house). The rest: automatic dynamic (at most one recompile per stage).
            stages = (torch.compile(_columns, dynamic=False),
                      torch.compile(_image), torch.compile(_crowded_columns, dynamic=False),
                      torch.compile(_column_chunk, dynamic=True),
                      torch.compile(_shade, dynamic=True),
                      *(torch.compile(f) for f in stages[5:]))
        self._stage_fns = stages
        (self._columns, self._image, self._crowded_columns, self._column_chunk, self._shade,
         self._unpack_rgb, self._prim_table, self._band_visibility) = stages

    def compiled_graphs(self) -> dict[str, int]:
        """Return the graphs compiled so far in this process for each stage (0 each when
        not compiled; stages are shared by the renderers of a process)."""
        if not hasattr(self._columns, "_torchdynamo_orig_callable"):
            return dict.fromkeys(_STAGE_NAMES, 0)
        return {name: len(_debug_get_cache_entry_list(fn._torchdynamo_orig_callable.__code__))
                for name, fn in zip(_STAGE_NAMES, self._stage_fns, strict=True)}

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
        if pose.device not in self._rays:
            self._rays[pose.device] = Rays(cam, pose.device)
        rays = self._rays[pose.device]
        table = self._prim_table(sb)
        culled = band_prims(sb, table, pose, rays, st.band_columns, st.band_prisms,
                            self._band_size.get(pose.shape[0], 0), self._band_visibility)
        self._band_size[pose.shape[0]] = culled.prims.shape[2]
        bsz, nb, size = culled.prims.shape
        k, bw = min(st.candidates, size), cam.width // nb
        ang = pose[:, 2:3].double() - rays.angle
        dx, dy = torch.cos(ang).float(), torch.sin(ang).float()
        slopes = rays.slopes[0].view(1, nb, 1, bw), rays.slopes[-1].view(1, nb, 1, bw)
        fields, key, count = self._columns(
            culled.table, sb.holes, sb.storey_z, sb.building_z, pose,
            cam_z, storey, dx, dy, *slopes, k, self.rgb)
        # copies: views into nonzero's result would guard on their storage offset
        eb, band = (i.clone() for i in torch.nonzero(culled.seen > size, as_tuple=True))
        count = count.view(bsz, nb, bw).index_put((eb, band), torch.zeros((), dtype=count.dtype))
        over = [_overflow_columns(key, culled.prims, count.view(bsz, -1), k)]
        if eb.numel():  # the crowded bands again, from all the prisms they see
            if eb.numel() == 1:  # a dynamic size of 1 would be specialised (a recompile)
                eb, band = eb.repeat(2), band.repeat(2)
            wide = culled.order[eb, band, None, :_table_size(culled.most, sb.capacity)]
            for t, dim in ((eb, 0), (band, 0), (table, 2), (wide, 0), (wide, 2)):  # and P:
                torch._dynamo.mark_dynamic(t, dim)  # the capacity grows with the houses
            more, key, count = self._crowded_columns(
                table, wide, eb, band, sb.holes, sb.storey_z, sb.building_z, pose, cam_z,
                storey, dx, dy, *slopes, k, self.rgb)
            fields.view(*fields.shape[:3], nb, bw)[:, eb, :, band] = more.transpose(0, 1)
            ob, ow, n, order = _overflow_columns(key, wide, count, k)
            over.append((eb[ob], band[ob] * bw + ow, n, order))
        out = self._image(fields, pose, cam_z, dx, dy, rays.slopes, rays.inv_slope,
                          rays.cos_col, cam, st.depth_out_of_range)
        chunked = -(-max(o[3].shape[1] for o in over) // k) * k  # a multiple of k
        ob, ow, n = (torch.cat([o[i] for o in over]) for i in range(3))
        order = torch.cat([_padded(o[3], chunked) for o in over])
        if ob.numel() == 1:  # one column twice: a size of 1 would be specialised
            ob, ow, n, order = (t.repeat(2, *([1] * (t.dim() - 1))) for t in (ob, ow, n, order))
        if ob.numel():  # re-render the columns the first pass could not finish
            rows = table[ob]
            ray = (pose[ob, 0, None], pose[ob, 1, None], cam_z[ob, None], dx[ob, ow, None],
                   dy[ob, ow, None])
            state = blank_state((ob.numel(), cam.height), pose.device,
                                _ATTRIBUTES if self.rgb else 1)
            inv_slope = rays.inv_slope.t()[ow]  # once, not per chunk
            for start in range(0, int(n.max()), k):  # chunks in Python: no recompiles
                valid = torch.arange(start, start + k, device=n.device) < n
                state = self._column_chunk(rows, order[:, start:start + k], valid, *ray,
                                           inv_slope, state)
            res = self._shade(*state, ray[0], ray[1], ray[2], ray[3], ray[4],
                              rays.slopes.t()[ow], rays.cos_col[ow, None], cam,
                              st.depth_out_of_range)
            for name, val in res.items():
                out[name][ob, :, ow] = val
        if self.rgb:
            out["rgb"] = self._unpack_rgb(out["rgb"])
        return out


def _unpack_rgb(packed: torch.Tensor) -> torch.Tensor:
    """(..., 3) uint8 from RGB packed in the low bytes of int32 (little-endian); compiled,
    4x faster than eager's strided copy."""
    return packed.view(torch.uint8).view(*packed.shape, 4)[..., :3].contiguous()


def _rows(sb: SceneBatch, a: int, b: int) -> SceneBatch:
    return SceneBatch(*(getattr(sb, f)[a:b] for f in sb.__dataclass_fields__))


def render(sb: SceneBatch, pose: torch.Tensor, cam_z: torch.Tensor, storey: torch.Tensor,
           camera: Camera = Camera(), settings: RenderSettings = RenderSettings(),
           rgb: bool = True) -> dict[str, torch.Tensor]:
    """Render once, eagerly; see :class:`Renderer`."""
    return Renderer(camera, settings, rgb=rgb)(sb, pose, cam_z, storey)


def prim_table(sb: SceneBatch) -> torch.Tensor:
    """Return the (B, 12, P) float table of prisms: cx, cy, hx, hy, z0, z1, kind, r, g, b,
    texture scale, label (one contiguous row per field). The label packs the integer
    attributes into one float, (instance * 32 + semantic) * 8 + texture, exact below
    2^24, so compositing carries one attribute for three."""
    label = (sb.instance * LABEL_LIMITS["semantic"] + sb.semantic) * _TEXTURE_BASE + \
        sb.texture
    return torch.cat([sb.box, sb.z, sb.kind[..., None].float(), sb.color,
                      sb.texture_scale[..., None], label[..., None].float()],
                     -1).transpose(1, 2).contiguous()


def _table_size(need: int, capacity: int) -> int:
    """``need`` rounded up to 2^i or 3 * 2^i (few distinct shapes to compile), at most
    ``capacity``."""
    return min(capacity, next(s for s in _BAND_SIZES if s >= need))


def band_visibility(box: torch.Tensor, kind: torch.Tensor, pose: torch.Tensor,
                    centre: torch.Tensor, half: torch.Tensor
                    ) -> tuple[torch.Tensor, torch.Tensor]:
    """Return which prisms each band may see, (B, NB, P) bool, and every prism's place in
    the band's stable partition (seen first, each part in prism order), (B, NB, P) int64.

    ``box`` (B, P, 4) and ``kind`` (B, P) from the scene batch; ``centre`` / ``half``
    (NB,) the bands' wedges relative to the heading. A prism is seen when its bounding
    circle (radius r at distance d) meets the wedge widened by 1e-3 rad, or holds the
    camera: the angle between its centre and the wedge's axis is at most
    ``half + asin(r / d)``, tested on cosines (no per-band trigonometry).
    """
    v = box[..., :2] - pose[:, None, :2]  # (B, P, 2)
    d = v.norm(dim=-1)
    r = box[..., 2:].norm(dim=-1)
    axis = pose[:, 2:3] - centre  # (B, NB) the wedge's axis in the world
    along = v[:, None, :, 0] * torch.cos(axis)[..., None] + v[:, None, :, 1] * torch.sin(
        axis)[..., None]  # d cos(angle to the axis), (B, NB, P)
    s = (r / d.clamp_min(1e-6)).clamp(max=1.0)  # sin of the circle's half-angle
    c = torch.sqrt(1.0 - s * s)
    h = half + 1e-3  # the widened wedge: cos(h + spread) = cos h c - sin h s
    bound = d[:, None] * (torch.cos(h)[:, None] * c[:, None] - torch.sin(h)[:, None] * s[:, None])
    vis = ((d <= r + 1e-3)[:, None] | (along >= bound)) & (kind != PAD)[:, None]
    seen = vis.long().cumsum(-1)  # seen prisms up to and including each one
    ahead = seen[..., -1:] + torch.arange(vis.shape[-1], device=vis.device) - seen
    return vis, torch.where(vis, seen - 1, ahead)


class BandPrisms(NamedTuple):
    """What each band of columns may see (:func:`band_prims`): ``prims`` (B, NB, Pb) and
    ``table`` (B, 12, NB, Pb) for the first pass, ``order`` (B, NB, P) every prism (the
    ``seen`` (B, NB) seen ones first, each part in prism order), ``most`` the largest
    ``seen``.

    Attributes:
        prims: (B, NB, Pb) int64 prism indices of each band's first pass (padded with
            unseen prisms).
        table: (B, 12, NB, Pb) the :func:`prim_table` rows of ``prims``.
        order: (B, NB, P) int64 every prism, each band's seen ones first.
        seen: (B, NB) int64 number of prisms each band sees.
        most: the largest ``seen``.

    Examples:
        >>> from torchnav.sim.house import generate_house
        >>> sb = SceneBatch.empty(1, 64, torch.device("cpu")).write(torch.tensor([0]),
        ...                                                          [generate_house(3)])
        >>> culled = band_prims(sb, prim_table(sb), torch.tensor([[2.0, 2.0, 0.0]]),
        ...                     Rays(Camera(width=160), "cpu"), band_columns=16)
        >>> culled.prims.shape[:2], culled.most == int(culled.seen.max())
        (torch.Size([1, 10]), True)
    """

    prims: torch.Tensor
    table: torch.Tensor
    order: torch.Tensor
    seen: torch.Tensor
    most: int


def band_prims(sb: SceneBatch, table: torch.Tensor, pose: torch.Tensor, rays: Rays,
               band_columns: int, band_prisms: int = RenderSettings.band_prisms, min_size: int = 0,
               visibility=band_visibility) -> BandPrisms:
    """Return, per band of adjacent columns, the prisms whose bounding circle meets the
    band's wedge of rays, in prism order.

    Exact: a dropped prism cannot meet any ray of the band. The first pass holds Pb per
    band: the largest count, capped at ``band_prisms`` (bands that see more are left to
    the re-render) and at least ``min_size``, rounded up to 2^i or 3 * 2^i (few distinct
    shapes to compile); rows are padded with other, unseen prisms. ``visibility``:
    :func:`band_visibility` or its compiled twin.
    """
    width = rays.angle.shape[0]
    bw = max(c for c in range(1, min(band_columns, width) + 1) if width % c == 0)
    a = rays.angle.view(-1, bw)
    centre, half = ((a[:, 0] + a[:, -1]) / 2).float(), ((a[:, -1] - a[:, 0]) / 2).float()
    vis, place = visibility(sb.box, sb.kind, pose, centre, half)
    seen = vis.sum(-1)
    most = int(seen.max())
    size = _table_size(max(min(most, band_prisms), min_size), sb.capacity)
    prisms = torch.arange(vis.shape[-1], device=vis.device).expand_as(place)
    order = torch.empty_like(place).scatter_(-1, place, prisms)
    first = order[..., :size].contiguous()
    bsz, nb = order.shape[:2]
    band_table = table.gather(2, first.view(bsz, 1, -1).expand(-1, table.shape[1], -1))
    return BandPrisms(first, band_table.view(bsz, -1, nb, size), order, seen, most)
