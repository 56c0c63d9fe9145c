"""Seeded procedural houses: plans, walls, slabs, stairs and furnished rooms.

``generate_house(seed, storeys)`` is a pure function of its arguments (numpy's PCG64
stream): the same seed gives a bit-identical house on every machine.

>>> h = generate_house(7)
>>> 3 <= len(h.rooms) <= 9 and h.num_storeys == 1
True
"""

from __future__ import annotations

import numpy as np

from torchnav.categories import BACKGROUND, OTHER, category_id
from torchnav.sim import furniture as fu
from torchnav.sim.layout import STAIRWELL_SIZE, Opening, Plan, floor_plan, shared_edge
from torchnav.sim.palettes import Palette, palette, pick
from torchnav.sim.scene import (
    PLAIN,
    PLANKS,
    Door,
    House,
    ObjectInstance,
    PrimitiveList,
    Room,
)

WALL = 0.05  # half-wall thickness (each room owns the inner half of its walls)
CELL = 0.05
STOREY_PITCH = 3.0  # floor-to-floor height of two-storey houses
STEPS = 16
STEP_RUN = 0.28
STAIR_WIDTH = 1.0
GENERATOR_VERSION = 2


def scene_id(seed: int, storeys: int = 1, appearance: str = "A") -> str:
    """Return the canonical scene id that regenerates the house of ``seed``."""
    return f"tn{GENERATOR_VERSION}-s{seed:06d}-f{storeys}-{appearance}"


def parse_scene_id(sid: str) -> tuple[int, int, str]:
    """Return (seed, storeys, appearance) of a scene id made by :func:`scene_id`."""
    try:
        version, seed, floors, appearance = sid.split("-")
        if not version.startswith("tn") or seed[0] != "s" or floors[0] != "f":
            raise ValueError
        parsed = int(seed[1:]), int(floors[1:]), appearance
        made_by = int(version[2:])
    except (ValueError, IndexError):
        raise ValueError(
            f"scene_id={sid!r} is not a torchnav scene id (expected 'tn{GENERATOR_VERSION}-"
            "s<seed>-f<1|2>-<appearance>')"
        ) from None
    if made_by != GENERATOR_VERSION:
        raise ValueError(
            f"scene_id={sid!r} names a house of generator version {made_by}; this torchnav "
            f"generates version {GENERATOR_VERSION}: regenerate the episodes with "
            "recipes/make_splits.py")
    return parsed


def house_from_scene_id(sid: str) -> House:
    """Regenerate the house named by a scene id."""
    seed, storeys, appearance = parse_scene_id(sid)
    return generate_house(seed, storeys, appearance)


class _Canvas:
    """Occupancy raster of a room interior used to place furniture without overlap."""

    def __init__(self, room: Room):
        x0, y0, x1, y1 = room.rect
        self.x0, self.y0 = x0 + WALL, y0 + WALL
        self.x1, self.y1 = x1 - WALL, y1 - WALL
        self.nx = max(1, int(round((self.x1 - self.x0) / CELL)))
        self.ny = max(1, int(round((self.y1 - self.y0) / CELL)))
        self.taken = np.zeros((self.ny, self.nx), dtype=bool)

    def _cells(self, rect):
        x0, y0, x1, y1 = rect
        i0 = int(np.floor((x0 - self.x0) / CELL))
        i1 = int(np.ceil((x1 - self.x0) / CELL))
        j0 = int(np.floor((y0 - self.y0) / CELL))
        j1 = int(np.ceil((y1 - self.y0) / CELL))
        return i0, i1, j0, j1

    def free(self, rect) -> bool:
        i0, i1, j0, j1 = self._cells(rect)
        if i0 < 0 or j0 < 0 or i1 > self.nx or j1 > self.ny:
            return False
        return not self.taken[j0:j1, i0:i1].any()

    def take(self, rect) -> None:
        i0, i1, j0, j1 = self._cells(rect)
        self.taken[max(j0, 0):max(j1, 0), max(i0, 0):max(i1, 0)] = True


def _rect(cx, cy, w, d, quarter):
    hx, hy = (w / 2, d / 2) if quarter % 2 == 0 else (d / 2, w / 2)
    return cx - hx, cy - hy, cx + hx, cy + hy


class _Furnisher:
    """Places the objects of one room and records instances and surfaces."""

    def __init__(self, rng, pal: Palette, prims: PrimitiveList, objects: list,
                 room: Room, room_index: int, floor_z: float, openings: list[Opening]):
        self.rng, self.pal, self.prims, self.objects = rng, pal, prims, objects
        self.room, self.room_index, self.floor_z = room, room_index, floor_z
        self.canvas = _Canvas(room)
        self.surfaces: list[fu.Surface] = []
        self.small: list[tuple[float, float, float, float]] = []
        for op in openings:  # keep doorways clear
            lo, hi = op.span
            if op.axis == "x":
                self.canvas.take((lo - 0.2, op.line - 1.0, hi + 0.2, op.line + 1.0))
            else:
                self.canvas.take((op.line - 1.0, lo - 0.2, op.line + 1.0, hi + 0.2))

    def _new(self, semantic: int, center, quarter) -> fu.Placement:
        inst = len(self.objects) + 1
        return fu.Placement(self.prims, center, quarter, self.floor_z, semantic, inst)

    def _record(self, place: fu.Placement, n0: int) -> None:
        rows = np.array(self.prims.rows[n0:], dtype=np.float64)
        if rows.size == 0:
            return
        x0 = float((rows[:, 1] - rows[:, 3]).min())
        y0 = float((rows[:, 2] - rows[:, 4]).min())
        x1 = float((rows[:, 1] + rows[:, 3]).max())
        y1 = float((rows[:, 2] + rows[:, 4]).max())
        bbox = (x0, y0, x1, y1, float(rows[:, 5].min()), float(rows[:, 6].max()))
        self.objects.append(ObjectInstance(place.instance, place.semantic, self.room.storey,
                                           self.room_index, bbox))

    def build(self, semantic: int, center, quarter, template, *args) -> float:
        """Build one object instance from a template; return its top height."""
        n0 = len(self.prims.rows)
        place = self._new(semantic, center, quarter)
        top = template(place, self.rng, self.pal, *args)
        self._record(place, n0)
        return top

    def against_wall(self, w: float, d: float, clear: float = 0.5, tries: int = 40,
                     sides=(0, 1, 2, 3)):
        """Return (center, quarter) for a w x d object backed onto a wall, or None."""
        c = self.canvas
        for _ in range(tries):
            side = sides[int(self.rng.integers(len(sides)))]
            quarter = {0: 0, 1: 3, 2: 2, 3: 1}[side]  # S wall faces +y, W faces +x, ...
            fw, fd = (w, d) if quarter % 2 == 0 else (d, w)
            if c.x1 - c.x0 < fw or c.y1 - c.y0 < fd:
                continue
            if side == 0:
                cx, cy = self.rng.uniform(c.x0 + fw / 2, c.x1 - fw / 2), c.y0 + fd / 2 + 0.01
            elif side == 2:
                cx, cy = self.rng.uniform(c.x0 + fw / 2, c.x1 - fw / 2), c.y1 - fd / 2 - 0.01
            elif side == 3:
                cx, cy = c.x0 + fw / 2 + 0.01, self.rng.uniform(c.y0 + fd / 2, c.y1 - fd / 2)
            else:
                cx, cy = c.x1 - fw / 2 - 0.01, self.rng.uniform(c.y0 + fd / 2, c.y1 - fd / 2)
            rect = _rect(cx, cy, w, d, quarter)
            front = _rect(*self._front(cx, cy, d, quarter, clear), w, clear, quarter)
            if c.free(rect) and c.free(front):
                c.take(rect)
                return (float(cx), float(cy)), quarter
        return None

    @staticmethod
    def _front(cx, cy, d, quarter, clear):
        dx, dy = [(0, 1), (-1, 0), (0, -1), (1, 0)][quarter]
        off = d / 2 + clear / 2
        return cx + dx * off, cy + dy * off

    def in_middle(self, w: float, d: float, margin: float, tries: int = 40):
        """Return a centre for a w x d object with ``margin`` free all around, or None."""
        c = self.canvas
        for _ in range(tries):
            if c.x1 - c.x0 < w + 2 * margin or c.y1 - c.y0 < d + 2 * margin:
                return None
            cx = self.rng.uniform(c.x0 + w / 2 + margin, c.x1 - w / 2 - margin)
            cy = self.rng.uniform(c.y0 + d / 2 + margin, c.y1 - d / 2 - margin)
            big = (cx - w / 2 - margin, cy - d / 2 - margin, cx + w / 2 + margin,
                   cy + d / 2 + margin)
            if c.free(big):
                c.take((cx - w / 2 - 0.1, cy - d / 2 - 0.1, cx + w / 2 + 0.1, cy + d / 2 + 0.1))
                return float(cx), float(cy)
        return None

    def surface(self, center, w, d, quarter, z) -> None:
        x0, y0, x1, y1 = _rect(center[0], center[1], w, d, quarter)
        self.surfaces.append(fu.Surface((x0 + 0.05, y0 + 0.05, x1 - 0.05, y1 - 0.05), z))

    def small_objects(self, count: int, kinds: tuple[str, ...]) -> None:
        """Put ``count`` small objects of ``kinds`` on this room's surfaces."""
        for _ in range(count):
            if not self.surfaces:
                return
            s = self.surfaces[int(self.rng.integers(len(self.surfaces)))]
            kind = kinds[int(self.rng.integers(len(kinds)))]
            x0, y0, x1, y1 = s.rect
            if x1 - x0 < 0.3 or y1 - y0 < 0.3:
                continue
            for _t in range(10):
                cx, cy = self.rng.uniform(x0 + 0.13, x1 - 0.13), self.rng.uniform(y0 + 0.13,
                                                                                  y1 - 0.13)
                r = (cx - 0.16, cy - 0.16, cx + 0.16, cy + 0.16)
                if all(r[2] < o[0] or r[0] > o[2] or r[3] < o[1] or r[1] > o[3]
                       for o in self.small):
                    self.small.append(r)
                    self._small(kind, (float(cx), float(cy)), s.z - self.floor_z)
                    break

    def _small(self, kind: str, center, base_z: float) -> None:
        q = int(self.rng.integers(4))
        cid = category_id(kind)
        if kind == "book":
            self.build(cid, center, q, fu.book, base_z, bool(self.rng.random() < 0.5))
        else:
            self.build(cid, center, q, getattr(fu, kind), base_z)

    # --- room recipes ------------------------------------------------------------

    def plant(self, p: float) -> None:
        if self.rng.random() < p:
            spot = self.against_wall(0.6, 0.6, clear=0.2)
            if spot:
                self.build(category_id("potted plant"), *spot, fu.potted_plant)

    def cabinet(self, w, d, h, clear=0.5, small=0, kinds=("vase", "book", "clock", "bottle")):
        spot = self.against_wall(w, d, clear=clear)
        if spot:
            self.build(OTHER, *spot, fu.cabinet, w, d, h)
            self.surface(spot[0], w, d, spot[1], self.floor_z + h)
            self.small_objects(small, kinds)
        return spot

    def bookshelf(self, p: float) -> None:
        if self.rng.random() >= p:
            return
        w = float(self.rng.uniform(0.7, 1.0))
        spot = self.against_wall(w, 0.32, clear=0.5)
        if spot is None:
            return
        boards = self.build(OTHER, *spot, fu.bookshelf, w)
        (cx, cy), q = spot
        for z in boards:
            if self.rng.random() < 0.7:
                kind = "book" if self.rng.random() < 0.75 else str(
                    self.rng.choice(["clock", "vase", "bottle"]))
                if kind == "book":
                    self.build(category_id("book"), (cx, cy), q, fu.book, z, False)
                else:
                    self._small(kind, (cx, cy), z)

    def bedroom(self) -> None:
        w = float(self.rng.choice([0.95, 1.4, 1.6, 1.8]))
        d = float(self.rng.uniform(1.95, 2.1))
        spot = self.against_wall(w, d, clear=0.6)
        if spot:
            self.build(category_id("bed"), *spot, fu.bed, w, d)
            for _ in range(int(self.rng.integers(1, 3))):
                self.cabinet(0.45, 0.4, 0.55, clear=0.3, small=1,
                             kinds=("clock", "book", "cup", "bottle", "vase"))
        if self.rng.random() < 0.7:
            self.cabinet(float(self.rng.uniform(1.0, 1.6)), 0.6, 2.0, clear=0.6)
        if self.rng.random() < 0.4:
            spot = self.against_wall(1.2, 0.6, clear=0.8)
            if spot:
                self.build(OTHER, *spot, fu.dining_table, 1.2, 0.6)
                self.surface(spot[0], 1.2, 0.6, spot[1], self.floor_z + 0.76)
                self.small_objects(2, ("book", "cup", "bottle", "clock"))
                (cx, cy), q = spot
                dx, dy = [(0, 1), (-1, 0), (0, -1), (1, 0)][q]
                self.build(category_id("chair"), (cx + dx * 0.4, cy + dy * 0.4), (q + 2) % 4,
                           fu.chair)
        if self.rng.random() < 0.15:
            self._tv_on_stand()
        self.plant(0.3)

    def bathroom(self) -> None:
        spot = self.against_wall(0.45, 0.7, clear=0.5)
        if spot:
            self.build(category_id("toilet"), *spot, fu.toilet)
        spot = self.against_wall(0.6, 0.56, clear=0.5)
        if spot:
            self.build(category_id("sink"), *spot, fu.sink, 0.82)
            self.surface(spot[0], 0.6, 0.56, spot[1], self.floor_z + 0.82)
            self.small_objects(int(self.rng.integers(0, 2)), ("bottle", "cup"))
        if self.rng.random() < 0.5:
            spot = self.against_wall(1.6, 0.72, clear=0.4)
            if spot:
                self.build(OTHER, *spot, fu.bathtub)
        self.plant(0.2)

    def _tv_on_stand(self):
        w = float(self.rng.uniform(1.1, 1.6))
        spot = self.cabinet(w, 0.42, 0.5, clear=1.2)
        if spot:
            self.build(category_id("tv"), *spot, fu.tv, 0.5, min(w - 0.1, 1.3))
        return spot

    def living_room(self) -> None:
        for _ in range(1 + int(self.rng.random() < 0.25)):
            w = float(self.rng.uniform(1.7, 2.3))
            spot = self.against_wall(w, 0.95, clear=1.0)
            if spot:
                self.build(category_id("couch"), *spot, fu.couch, w)
                (cx, cy), q = spot
                dx, dy = [(0, 1), (-1, 0), (0, -1), (1, 0)][q]
                ct = (cx + dx * 0.95, cy + dy * 0.95)
                if self.rng.random() < 0.7:
                    self.build(OTHER, ct, q, fu.dining_table, 1.0, 0.5)
                    self.objects[-1] = self.objects[-1]
                    self.surface(ct, 1.0, 0.5, q, self.floor_z + 0.76)
        if self.rng.random() < 0.9:
            self._tv_on_stand()
        if self.rng.random() < 0.5:
            spot = self.against_wall(0.5, 0.5, clear=0.5)
            if spot:
                self.build(category_id("chair"), *spot, fu.chair)
        self.bookshelf(0.6)
        self.small_objects(int(self.rng.integers(1, 4)), ("book", "cup", "vase", "clock"))
        self.plant(0.8)
        self.plant(0.4)

    def kitchen(self) -> None:
        c = self.canvas
        side = int(self.rng.integers(4))
        length = (c.x1 - c.x0) if side in (0, 2) else (c.y1 - c.y0)
        units = ["oven", "sink", "counter", "counter"]
        self.rng.shuffle(units)
        units = units[: max(2, int((length - 1.0) // 0.6))]
        for unit in units + ["refrigerator"]:
            w = 0.72 if unit == "refrigerator" else 0.6
            spot = self.against_wall(w, 0.66 if unit != "refrigerator" else 0.68, clear=0.7,
                                     sides=(side,))
            if spot is None:
                continue
            if unit == "oven":
                self.build(category_id("oven"), *spot, fu.oven)
            elif unit == "sink":
                self.build(category_id("sink"), *spot, fu.sink, 0.9)
                self.surface(spot[0], 0.6, 0.56, spot[1], self.floor_z + 0.9)
            elif unit == "counter":
                self.build(OTHER, *spot, fu.cabinet, 0.6, 0.6, 0.9)
                self.surface(spot[0], 0.6, 0.6, spot[1], self.floor_z + 0.9)
            else:
                self.build(category_id("refrigerator"), *spot, fu.refrigerator)
        self.small_objects(int(self.rng.integers(1, 4)), ("bottle", "cup", "vase"))
        if self.rng.random() < 0.4:
            self._table_with_chairs(1.0, 0.7, 2)
        self.plant(0.2)

    def _table_with_chairs(self, w, d, n_chairs):
        center = self.in_middle(w, d, margin=0.55)
        if center is None:
            return
        q = int(self.rng.integers(2))
        self.build(category_id("dining table"), center, q, fu.dining_table, w, d)
        self.surface(center, w, d, q, self.floor_z + 0.76)
        fw, fd = (w, d) if q == 0 else (d, w)
        seats = []
        long_x = fw >= fd
        n_side = max(1, n_chairs // 2)
        span = fw if long_x else fd
        for k in range(n_side):
            off = (k + 0.5) / n_side * span - span / 2
            for sgn in (-1, 1):
                if long_x:
                    seats.append(((center[0] + off, center[1] + sgn * (fd / 2 + 0.08)),
                                  0 if sgn < 0 else 2))
                else:
                    seats.append(((center[0] + sgn * (fw / 2 + 0.08), center[1] + off),
                                  3 if sgn < 0 else 1))
        for pos, quarter in seats[:n_chairs]:
            self.build(category_id("chair"), pos, quarter, fu.chair)
        self.small_objects(int(self.rng.integers(1, 4)), ("vase", "cup", "bottle", "book"))

    def dining_room(self) -> None:
        w = float(self.rng.uniform(1.2, 1.8))
        self._table_with_chairs(w, float(self.rng.uniform(0.8, 1.0)),
                                int(self.rng.choice([4, 4, 6])))
        if self.rng.random() < 0.5:
            self.cabinet(float(self.rng.uniform(1.0, 1.6)), 0.45, 0.85, small=2,
                         kinds=("clock", "vase", "bottle"))
        self.plant(0.5)

    def hallway(self) -> None:
        self.plant(0.3)

    def closet(self) -> None:
        if self.rng.random() < 0.6:
            self.cabinet(float(self.rng.uniform(0.5, 0.8)), 0.35, 1.6, clear=0.3, small=1,
                         kinds=("book", "bottle"))

    def stairwell(self) -> None:
        self.plant(0.3)


def _walls(prims: PrimitiveList, plan: Plan, z0: float, z1: float,
           wall_colors: list[tuple], wall_tex: list[int]) -> None:
    """Give every room the inner half of its walls, cut by doorways."""
    rooms = plan.rooms
    for i, room in enumerate(rooms):
        x0, y0, x1, y1 = room.rect
        edges = (("x", y0, x0, x1, +1), ("x", y1, x0, x1, -1), ("y", x0, y0, y1, +1),
                 ("y", x1, y0, y1, -1))
        for axis, line, lo, hi, inward in edges:
            gaps = []
            for op in plan.openings:
                if i in (op.a, op.b) and op.axis == axis and abs(op.line - line) < 1e-9:
                    gaps.append(op)
            cuts = sorted(gaps, key=lambda o: o.span[0])
            pieces, start = [], lo
            for op in cuts:
                pieces.append((start, op.span[0], z0, z1))
                if op.lintel is not None:
                    pieces.append((op.span[0], op.span[1], z0 + op.lintel, z1))
                start = op.span[1]
            pieces.append((start, hi, z0, z1))
            c = line + inward * WALL / 2
            for a, b, za, zb in pieces:
                if b - a < 1e-6:
                    continue
                center = ((a + b) / 2, c) if axis == "x" else (c, (a + b) / 2)
                half = ((b - a) / 2, WALL / 2) if axis == "x" else (WALL / 2, (b - a) / 2)
                prims.box(center, half, (za, zb), wall_colors[i], wall_tex[i], 0.3)


def _subtract(rect, hole):
    """Return rect minus an axis-aligned hole as up to four rectangles."""
    x0, y0, x1, y1 = rect
    hx0, hy0, hx1, hy1 = hole
    if hx0 >= x1 or hx1 <= x0 or hy0 >= y1 or hy1 <= y0:
        return [rect]
    out = []
    if hy0 > y0:
        out.append((x0, y0, x1, hy0))
    if hy1 < y1:
        out.append((x0, hy1, x1, y1))
    ya, yb = max(y0, hy0), min(y1, hy1)
    if hx0 > x0:
        out.append((x0, ya, hx0, yb))
    if hx1 < x1:
        out.append((hx1, ya, x1, yb))
    return out


def _slab(prims, rect, z, color, tex, storeys=0, walkable=False):
    x0, y0, x1, y1 = rect
    prims.box(((x0 + x1) / 2, (y0 + y1) / 2), ((x1 - x0) / 2, (y1 - y0) / 2), z, color, tex,
              0.6 if tex == PLANKS else 0.5, BACKGROUND, 0, walkable, storeys)


def _dims(rng, storeys: int) -> tuple[float, float, int]:
    if storeys == 1:
        area = rng.uniform(55.0, 290.0)
        n_rooms = int(np.clip(round(3 + (area - 55.0) / 235.0 * 6 + rng.normal(0, 0.7)), 3, 9))
    else:
        area = rng.uniform(52.0, 100.0)
        n_rooms = int(rng.integers(4, 6))
    ratio = rng.uniform(1.1, 1.7)
    lx = float(np.sqrt(area * ratio))
    ly = float(area / lx)
    if storeys == 2:
        lx = max(lx, STAIRWELL_SIZE[0] + 2.6)
        ly = max(ly, 6.2)
    return round(lx / CELL) * CELL, round(ly / CELL) * CELL, n_rooms


NAVIGABLE_AREA = (40.0, 200.0)


def generate_house(seed: int, storeys: int = 1, appearance: str = "A") -> House:
    """Return the house of ``seed`` with 1 or 2 storeys in an appearance domain.

    Draws are repeated (deterministically) until the navigable floor lies in
    ``NAVIGABLE_AREA`` m^2.
    """
    from torchnav.sim.occupancy import nav_grid

    if storeys not in (1, 2):
        raise ValueError(f"storeys={storeys} is not supported; allowed: [1, 2]")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed={seed!r} must be a non-negative integer")
    pal = palette(appearance)
    for attempt in range(100):
        house = _draw(int(seed), storeys, appearance, pal, attempt)
        if NAVIGABLE_AREA[0] <= nav_grid(house).navigable_area() <= NAVIGABLE_AREA[1]:
            return house
    raise RuntimeError(f"seed={seed}: no house within {NAVIGABLE_AREA} m^2 in 100 draws")


def _draw(seed: int, storeys: int, appearance: str, pal: Palette, attempt: int) -> House:
    rng = np.random.default_rng([GENERATOR_VERSION, seed, storeys, attempt])
    lx, ly, n_rooms = _dims(rng, storeys)
    ceiling = float(rng.uniform(2.5, 2.8)) if storeys == 1 else 2.6
    prims = PrimitiveList()
    rooms: list[Room] = []
    objects: list[ObjectInstance] = []
    doors = []
    holes: list[tuple[float, float, float, float]] = []
    storey_z = []
    stair = None
    if storeys == 2:
        x0s = 0.6
        stair = (x0s, WALL, x0s + STEPS * STEP_RUN, WALL + STAIR_WIDTH)
        holes.append(stair)
    for s in range(storeys):
        fz = s * STOREY_PITCH
        cz = fz + ceiling
        storey_z.append((fz, cz))
        plan = floor_plan(rng, lx, ly, s, n_rooms if s == 0 else max(4, n_rooms),
                          stairwell=storeys == 2, multi=storeys == 2)
        base = len(rooms)
        wall_colors = [pick(rng, pal.wall, 0.03) for _ in plan.rooms]
        wall_tex = [pal.wall_textures[int(rng.integers(len(pal.wall_textures)))]
                    for _ in plan.rooms]
        _walls(prims, plan, fz, cz, wall_colors, wall_tex)
        for room in plan.rooms:
            floor_color, floor_tex = pal.floor_by_room[room.kind][
                int(rng.integers(len(pal.floor_by_room[room.kind])))]
            rects = [room.rect]
            for hole in holes if s > 0 else []:
                rects = [p for r in rects for p in _subtract(r, hole)]
            bottom = fz - 0.05 if s == 0 else fz - (STOREY_PITCH - ceiling) + 0.05
            for r in rects:
                _slab(prims, r, (bottom, fz), floor_color, floor_tex, 1 << s, True)
            up = [room.rect]
            for hole in holes if s + 1 < storeys else []:
                up = [p for r in up for p in _subtract(r, hole)]
            for r in up:
                _slab(prims, r, (cz, cz + 0.05), pal.ceiling, PLAIN)
        for k, room in enumerate(plan.rooms):
            rooms.append(room)
            ops = [op for op in plan.openings if k in (op.a, op.b)]
            f = _Furnisher(rng, pal, prims, objects, room, base + k, fz, ops)
            if room.kind == "stairwell":
                f.canvas.take((0.0, 0.0, STAIRWELL_SIZE[0], WALL + STAIR_WIDTH + 0.5))
            getattr(f, room.kind.replace(" ", "_"))()
        for op in plan.openings:
            edge = shared_edge(plan.rooms[op.a], plan.rooms[op.b])
            assert edge is not None
            mid = (op.span[0] + op.span[1]) / 2
            center = (mid, op.line) if op.axis == "x" else (op.line, mid)
            doors.append(Door(s, (base + op.a, base + op.b), center, op.span[1] - op.span[0],
                              op.axis))
    if stair is not None:
        _stairs(prims, rng, pal, stair, ceiling)
    return House(
        scene_id=scene_id(seed, storeys, appearance),
        seed=seed,
        primitives=prims.build(),
        storeys=tuple(storey_z),
        rooms=tuple(rooms),
        objects=tuple(objects),
        doors=tuple(doors),
        holes=tuple(holes),
        bounds=(0.0, 0.0, lx, ly),
        appearance=appearance,
    )


def _stairs(prims, rng, pal, stair, ceiling) -> None:
    """Solid steps from storey 0 to storey 1 and a railing along the opening above."""
    x0, y0, x1, y1 = stair
    wood = pick(rng, pal.wood)
    rise = STOREY_PITCH / STEPS
    for i in range(STEPS):
        a = x0 + i * STEP_RUN
        prims.box((a + STEP_RUN / 2, (y0 + y1) / 2), (STEP_RUN / 2, (y1 - y0) / 2),
                  (0.0, (i + 1) * rise), wood, PLANKS, 0.3, BACKGROUND, 0, True, 0b11)
    rail = pick(rng, pal.metal)
    top = STOREY_PITCH
    prims.box(((x0 + x1) / 2, y1 + 0.02), ((x1 - x0) / 2, 0.02), (top, top + 0.95), rail)
    prims.box((x0 - 0.02, (y0 + y1) / 2), (0.02, (y1 - y0) / 2 + 0.04), (top, top + 0.95), rail)
