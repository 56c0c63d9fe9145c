"""Object templates: every category built from several prisms.

A template writes its parts in a local frame whose front faces +y' and whose
footprint is centred on the origin, then :class:`Placement` rotates it by a multiple
of 90 degrees into the world. Look-alike pairs share parts on purpose: a bed and a
couch both have a low fabric base with an upright back, a chair is a small couch.
"""

from __future__ import annotations

from dataclasses import dataclass

from torchnav.categories import OTHER
from torchnav.sim.palettes import Palette, pick
from torchnav.sim.scene import PLAIN, PLANKS, PrimitiveList

# local footprint (width along x', depth along y') drawn per template, in metres
Size = tuple[float, float]


@dataclass
class Placement:
    """Where a template goes: world centre, quarter turns, floor height, labels.

    ``quarter`` k turns the local front (+y') to world direction +y, -x, -y, +x for
    k = 0, 1, 2, 3.

    Args:
        prims: the builder the template's prisms are appended to.
        center: world (x, y) of the template's local origin, metres.
        quarter: number of counter-clockwise quarter turns (taken modulo 4).
        floor_z: world height of the floor the template stands on, metres.
        semantic: category id of the parts (``torchnav.categories``); a part may
            override it.
        instance: instance id of every part (> 0 for objects; 0 is structure).

    Examples:
        >>> import numpy as np
        >>> from torchnav.sim.palettes import palette
        >>> from torchnav.sim.scene import PrimitiveList
        >>> prims = PrimitiveList()
        >>> place = Placement(prims, (1.0, 1.0), 0, 0.0, semantic=0, instance=1)
        >>> top = chair(place, np.random.default_rng(0), palette("A"))
        >>> len(prims.rows)
        6
    """

    prims: PrimitiveList
    center: tuple[float, float]
    quarter: int
    floor_z: float
    semantic: int
    instance: int

    def _to_world(self, lx: float, ly: float) -> tuple[float, float]:
        c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][self.quarter % 4]
        return self.center[0] + c * lx - s * ly, self.center[1] + s * lx + c * ly

    def box(self, lx, ly, hx, hy, z0, z1, color, texture=PLAIN, scale=1.0, semantic=None):
        """Add a box given in local coordinates and heights above the floor.

        Args:
            lx: local x' of the box's centre, metres.
            ly: local y' of the box's centre, metres.
            hx: half extent along x', metres.
            hy: half extent along y', metres.
            z0: bottom above the floor, metres.
            z1: top above the floor, metres.
            color: RGB in [0, 1].
            texture: texture id (``torchnav.sim.scene``).
            scale: metres per texture period.
            semantic: category id of this part; None: the placement's.
        """
        wx, wy = self._to_world(lx, ly)
        half = (hx, hy) if self.quarter % 2 == 0 else (hy, hx)
        self.prims.box((wx, wy), half, (self.floor_z + z0, self.floor_z + z1), color, texture,
                       scale, self.semantic if semantic is None else semantic, self.instance)

    def cylinder(self, lx, ly, r, z0, z1, color, texture=PLAIN, scale=1.0, semantic=None):
        """Add an upright cylinder given in local coordinates."""
        self.prims.cylinder(self._to_world(lx, ly), r, (self.floor_z + z0, self.floor_z + z1),
                            color, texture, scale,
                            self.semantic if semantic is None else semantic, self.instance)


@dataclass(frozen=True)
class Surface:
    """A horizontal surface small objects can stand on (world rect, height).

    Attributes:
        rect: the surface's world footprint (x0, y0, x1, y1), metres.
        z: world height of the surface, metres.

    Examples:
        >>> top = Surface((0.0, 0.0, 1.2, 0.8), z=0.76)
        >>> x0, y0, x1, y1 = top.rect
        >>> round((x1 - x0) * (y1 - y0), 2), top.z
        (0.96, 0.76)
    """

    rect: tuple[float, float, float, float]
    z: float


def _legs(p: Placement, w, d, h, r, color, inset=0.03):
    for sx in (-1, 1):
        for sy in (-1, 1):
            p.box(sx * (w / 2 - inset - r), sy * (d / 2 - inset - r), r, r, 0.0, h, color)


def chair(p: Placement, rng, pal: Palette) -> float:
    """A chair: four legs, a seat and a backrest; returns the seat height."""
    w, d = rng.uniform(0.42, 0.5), rng.uniform(0.42, 0.5)
    seat = rng.uniform(0.42, 0.47)
    fabric = rng.random() < 0.6
    body = pick(rng, pal.fabric) if fabric else pick(rng, pal.wood)
    tex = pal.fabric_texture if fabric else PLANKS
    _legs(p, w, d, seat, 0.02, pick(rng, pal.wood), inset=0.0)
    p.box(0, 0, w / 2, d / 2, seat, seat + 0.05, body, tex, 0.2)
    p.box(0, -d / 2 + 0.03, w / 2, 0.03, seat + 0.05, seat + rng.uniform(0.4, 0.5), body, tex, 0.2)
    return seat + 0.05


def couch(p: Placement, rng, pal: Palette, w: float) -> float:
    """A couch of width ``w``: low base, seat cushions, back and armrests."""
    d = rng.uniform(0.85, 0.95)
    body = pick(rng, pal.fabric)
    tex = pal.fabric_texture
    legs = pick(rng, pal.wood)
    _legs(p, w, d, 0.08, 0.03, legs)
    p.box(0, 0.05, w / 2 - 0.2, d / 2 - 0.05, 0.08, 0.45, body, tex, 0.25)
    p.box(0, -d / 2 + 0.11, w / 2, 0.11, 0.08, rng.uniform(0.8, 0.9), body, tex, 0.25)
    for sx in (-1, 1):
        p.box(sx * (w / 2 - 0.1), 0.11, 0.1, d / 2 - 0.11, 0.08, 0.62, body, tex, 0.25)
    return 0.45


def bed(p: Placement, rng, pal: Palette, w: float, d: float) -> float:
    """A bed of width ``w`` and length ``d``: frame, mattress, cover, headboard, pillows."""
    frame = pick(rng, pal.wood)
    cover = pick(rng, pal.fabric)
    _legs(p, w, d, 0.1, 0.03, frame)
    p.box(0, 0, w / 2, d / 2, 0.1, 0.32, frame, PLANKS, 0.3)
    p.box(0, 0.03, w / 2 - 0.03, d / 2 - 0.06, 0.32, 0.55, cover, pal.fabric_texture, 0.25)
    head = rng.uniform(0.85, 1.1)
    head_color = cover if rng.random() < 0.4 else frame
    p.box(0, -d / 2 + 0.04, w / 2, 0.04, 0.1, head, head_color, PLANKS, 0.3)
    n = 1 if w < 1.2 else 2
    for i in range(n):
        cx = 0.0 if n == 1 else (i - 0.5) * w / 2
        p.box(cx, -d / 2 + 0.3, min(0.32, w / 4 - 0.02), 0.18, 0.55, 0.66, pick(rng, pal.white))
    return 0.55


def potted_plant(p: Placement, rng, pal: Palette, size: float = 0.6) -> float:
    """A potted plant: pot, stem and two or three foliage layers, all inside a ``size``
    x ``size`` footprint (the foliage is clipped to it, so a plant by a wall stays out
    of the wall)."""
    r = rng.uniform(0.12, 0.2)
    widest = size / 2 - 0.01
    pot_h = rng.uniform(0.25, 0.4)
    p.cylinder(0, 0, r, 0.0, pot_h, pick(rng, pal.terracotta))
    p.cylinder(0, 0, 0.025, pot_h, pot_h + 0.15, pick(rng, pal.wood))
    z = pot_h + 0.12
    for _ in range(int(rng.integers(2, 4))):
        h = rng.uniform(0.2, 0.4)
        p.cylinder(0, 0, min(rng.uniform(r + 0.05, r + 0.22), widest), z, z + h,
                   pick(rng, pal.green, 0.1), pal.fabric_texture, 0.1)
        z += h
    return z


def toilet(p: Placement, rng, pal: Palette) -> float:
    """A toilet: pedestal, bowl, seat and tank (back to the wall)."""
    white = pick(rng, pal.white, 0.02)
    p.cylinder(0, 0.08, 0.14, 0.0, 0.3, white)
    p.cylinder(0, 0.08, 0.2, 0.3, 0.4, white)
    p.cylinder(0, 0.08, 0.21, 0.4, 0.43, pick(rng, pal.white, 0.02))
    p.box(0, -0.22, 0.2, 0.09, 0.3, rng.uniform(0.72, 0.82), white)
    return 0.43


def tv(p: Placement, rng, pal: Palette, base_z: float, w: float) -> float:
    """A flat tv standing at ``base_z`` (stand top or wall mount)."""
    h = w * rng.uniform(0.55, 0.6)
    frame = pick(rng, pal.metal)
    p.box(0, 0, 0.12, 0.08, base_z, base_z + 0.05, frame)
    p.box(0, 0, w / 2, 0.03, base_z + 0.05, base_z + 0.05 + h, frame)
    p.box(0, 0.031, w / 2 - 0.03, 0.002, base_z + 0.08, base_z + 0.02 + h, pick(rng, pal.screen))
    return base_z + 0.05 + h


def dining_table(p: Placement, rng, pal: Palette, w: float, d: float) -> float:
    """A table of footprint ``w`` x ``d``: top and four legs."""
    wood = pick(rng, pal.wood)
    _legs(p, w, d, 0.72, 0.03, wood, inset=0.06)
    p.box(0, 0, w / 2, d / 2, 0.72, 0.76, wood, PLANKS, 0.4)
    return 0.76


def oven(p: Placement, rng, pal: Palette) -> float:
    """An oven: body, dark glass door, handle and cooktop."""
    body = pick(rng, pal.metal if rng.random() < 0.6 else pal.white, 0.03)
    p.box(0, 0, 0.3, 0.3, 0.0, 0.88, body)
    p.box(0, 0.301, 0.24, 0.002, 0.15, 0.68, pick(rng, pal.screen))
    p.box(0, 0.32, 0.2, 0.015, 0.71, 0.74, pick(rng, pal.metal))
    p.box(0, 0, 0.29, 0.29, 0.88, 0.9, pick(rng, pal.screen))
    return 0.9


def sink(p: Placement, rng, pal: Palette, cabinet_top: float) -> float:
    """A sink basin and faucet on top of a cabinet (the cabinet is OTHER)."""
    p.box(0, 0, 0.3, 0.28, 0.0, cabinet_top, pick(rng, pal.wood), PLANKS, 0.3, semantic=OTHER)
    basin = pick(rng, pal.white if rng.random() < 0.5 else pal.metal, 0.02)
    p.cylinder(0, 0.03, 0.2, cabinet_top, cabinet_top + 0.07, basin)
    p.cylinder(0, -0.2, 0.02, cabinet_top, cabinet_top + 0.25, pick(rng, pal.metal))
    return cabinet_top


def refrigerator(p: Placement, rng, pal: Palette) -> float:
    """A refrigerator: tall body with a freezer seam and two handles."""
    h = rng.uniform(1.7, 1.9)
    body = pick(rng, pal.white if rng.random() < 0.5 else pal.metal, 0.03)
    p.box(0, 0, 0.35, 0.33, 0.0, h, body)
    p.box(0, 0.331, 0.34, 0.003, h * 0.62, h * 0.63, pick(rng, pal.screen))
    for z0 in (h * 0.3, h * 0.7):
        p.box(0.28, 0.35, 0.015, 0.02, z0, z0 + 0.25, pick(rng, pal.metal))
    return h


def book(p: Placement, rng, pal: Palette, base_z: float, lying: bool) -> float:
    """A book lying flat, or a short row of standing books, at ``base_z``."""
    colors = pal.fabric + pal.ceramic
    if lying:
        th = rng.uniform(0.025, 0.05)
        hx, hy = rng.uniform(0.07, 0.09), rng.uniform(0.1, 0.12)
        cover = pick(rng, colors, 0.1)
        p.box(0, 0, hx, hy, base_z, base_z + 0.006, cover)
        p.box(0.004, 0, hx - 0.006, hy - 0.006, base_z + 0.006, base_z + th - 0.006,
              pick(rng, pal.white, 0.05))
        p.box(0, 0, hx, hy, base_z + th - 0.006, base_z + th, cover)
        return base_z + th
    n = int(rng.integers(3, 7))
    x = -0.025 * n
    top = base_z
    for _ in range(n):
        t = rng.uniform(0.02, 0.035)
        h = rng.uniform(0.18, 0.26)
        p.box(x + t, 0, t, rng.uniform(0.07, 0.09), base_z, base_z + h, pick(rng, colors, 0.1))
        x += 2 * t + 0.003
        top = max(top, base_z + h)
    return top


def clock(p: Placement, rng, pal: Palette, base_z: float) -> float:
    """A standing clock: body with a white face on its front."""
    w, h = rng.uniform(0.16, 0.24), rng.uniform(0.16, 0.26)
    p.box(0, 0, w / 2, 0.035, base_z, base_z + h, pick(rng, pal.wood + pal.metal))
    p.box(0, 0.036, w / 2 - 0.02, 0.002, base_z + 0.02, base_z + h - 0.02, pick(rng, pal.white))
    return base_z + h


def vase(p: Placement, rng, pal: Palette, base_z: float) -> float:
    """A vase: body and neck."""
    r = rng.uniform(0.05, 0.09)
    h = rng.uniform(0.18, 0.3)
    color = pick(rng, pal.ceramic)
    p.cylinder(0, 0, r, base_z, base_z + h, color)
    p.cylinder(0, 0, r * 0.55, base_z + h, base_z + h + 0.08, color)
    return base_z + h + 0.08


def cup(p: Placement, rng, pal: Palette, base_z: float) -> float:
    """A cup with a handle."""
    color = pick(rng, pal.ceramic + pal.white)
    p.cylinder(0, 0, 0.04, base_z, base_z + 0.09, color)
    p.box(0.05, 0, 0.012, 0.006, base_z + 0.02, base_z + 0.07, color)
    return base_z + 0.09


def bottle(p: Placement, rng, pal: Palette, base_z: float) -> float:
    """A bottle: body and neck."""
    color = pick(rng, pal.glass)
    h = rng.uniform(0.16, 0.24)
    p.cylinder(0, 0, 0.035, base_z, base_z + h, color)
    p.cylinder(0, 0, 0.013, base_z + h, base_z + h + 0.08, color)
    return base_z + h + 0.08


# --- furniture outside the 15 categories (semantic OTHER) ----------------------------

def cabinet(p: Placement, rng, pal: Palette, w: float, d: float, h: float) -> float:
    """A closed cabinet (tv stand, nightstand, counter, sideboard, wardrobe) whose top
    overhangs its body by 1 cm and fills the ``w`` x ``d`` footprint."""
    color = pick(rng, pal.wood + pal.white)
    p.box(0, 0, w / 2 - 0.01, d / 2 - 0.01, 0.0, h - 0.03, color, PLANKS, 0.4)
    p.box(0, 0, w / 2, d / 2, h - 0.03, h, pick(rng, pal.wood))
    return h


def bookshelf(p: Placement, rng, pal: Palette, w: float) -> list[float]:
    """An open bookshelf; returns the heights of its shelf boards."""
    color = pick(rng, pal.wood)
    d, h = 0.32, rng.uniform(1.6, 2.0)
    for sx in (-1, 1):
        p.box(sx * (w / 2 - 0.01), 0, 0.01, d / 2, 0.0, h, color)
    p.box(0, -d / 2 + 0.01, w / 2, 0.01, 0.0, h, color)
    boards = [0.05 + i * (h - 0.1) / 4 for i in range(5)]
    for z in boards:
        p.box(0, 0, w / 2 - 0.02, d / 2, z - 0.02, z, color)
    return boards[:-1]


def bathtub(p: Placement, rng, pal: Palette) -> float:
    """A bathtub block."""
    p.box(0, 0, 0.8, 0.36, 0.0, 0.55, pick(rng, pal.white, 0.02))
    return 0.55
