"""Floor plans: rooms along a corridor, doorways, closets and a stairwell.

A storey is a rectangle cut by a corridor (0.9-1.2 m wide) running along x; the
bands beside it are split into rooms and narrow closets (0.9-1.2 m), each opening
onto the corridor through a doorway of 0.8 m or more; living spaces next to each other
are joined by wide openings. Two-storey houses reserve the same stairwell rectangle
on both storeys.

>>> import numpy as np
>>> plan = floor_plan(np.random.default_rng(0), 10.0, 8.0, storey=0, num_rooms=5)
>>> plan.rooms[0].kind, len(plan.rooms) >= 4
('hallway', True)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from torchnav.sim.scene import Room

CORRIDOR_WIDTH = (0.9, 1.2)
CLOSET_WIDTH = (0.9, 1.2)
DOOR_WIDTH = (0.8, 1.0)
MIN_ROOM = 2.2
STAIRWELL_SIZE = (5.8, 2.3)  # length along x, depth along y


@dataclass
class Opening:
    """A doorway between rooms ``a`` and ``b`` on their shared wall line.

    Attributes:
        a: index of one room in :attr:`Plan.rooms`.
        b: index of the other room (0, the corridor, for a room's own doorway).
        axis: ``"x"``: the wall runs along x at y = ``line``; ``"y"``: along y at
            x = ``line``.
        line: the wall line's world coordinate, metres.
        span: (lo, hi) extent of the doorway along the wall, metres.
        lintel: height of the lintel above the floor, metres; None for no lintel.

    Examples:
        >>> import numpy as np
        >>> plan = floor_plan(np.random.default_rng(0), 10.0, 8.0, storey=0, num_rooms=5)
        >>> door = plan.openings[0]
        >>> plan.rooms[door.b].kind, door.axis, round(float(door.span[1] - door.span[0]), 2)
        ('hallway', 'x', 0.91)
    """

    a: int
    b: int
    axis: str  # "x": the wall runs along x at y = line
    line: float
    span: tuple[float, float]
    lintel: float | None  # height of the lintel above the floor, None for no lintel


@dataclass
class Plan:
    """Rooms of one storey and the openings between them.

    Args:
        storey: the storey's index (0 is the ground floor).
        rooms: the storey's rooms; ``rooms[0]`` is the corridor in plans made by
            :func:`floor_plan`.
        openings: doorways and wide openings between the rooms.

    Examples:
        >>> plan = Plan(0, [Room("hallway", (0.0, 0.0, 8.0, 1.0), 0)])
        >>> plan.rooms[0].area, plan.openings
        (8.0, [])
    """

    storey: int
    rooms: list[Room] = field(default_factory=list)
    openings: list[Opening] = field(default_factory=list)


def _split_band(rng, x0: float, x1: float, n: int, closets: int) -> list[tuple[float, float, bool]]:
    """Cut [x0, x1] into ``n`` rooms and ``closets`` narrow closets; (a, b, is_closet)."""
    widths_c = [float(rng.uniform(*CLOSET_WIDTH)) for _ in range(closets)]
    rest = (x1 - x0) - sum(widths_c)
    weights = rng.uniform(0.7, 1.3, size=n)
    widths = list(np.maximum(weights / weights.sum() * rest, MIN_ROOM))
    widths = [w * rest / sum(widths) for w in widths]
    kinds = [False] * n + [True] * closets
    ws = widths + widths_c
    order = rng.permutation(len(ws))
    out, x = [], x0
    for i in order:
        out.append((x, x + ws[i], kinds[i]))
        x += ws[i]
    a, b, c = out[-1]
    out[-1] = (a, x1, c)
    return out


def _assign_kinds(rng, areas: list[float], storey: int, multi: bool) -> list[str]:
    """Room types by size: largest living room, smallest bathroom, then the rest."""
    order = list(np.argsort(areas)[::-1])
    kinds = [""] * len(areas)
    if multi and storey == 1:
        pool = ["bedroom", "bedroom", "bedroom", "living room", "bedroom"]
    elif multi:
        pool = ["living room", "kitchen", "dining room", "bedroom", "bedroom"]
    else:
        pool = ["living room", "bedroom", "kitchen", "dining room", "bedroom", "bedroom"]
    if len(order) >= 2:
        kinds[order[-1]] = "bathroom"
        order = order[:-1]
    for k, i in enumerate(order):
        kinds[i] = pool[k % len(pool)]
    if multi and storey == 0 and len(areas) <= 2:
        kinds[order[0]] = "living room"
    return kinds


def floor_plan(rng: np.random.Generator, lx: float, ly: float, storey: int, num_rooms: int,
               stairwell: bool = False, multi: bool = False) -> Plan:
    """Return the plan of one storey of size ``lx`` x ``ly`` with about ``num_rooms`` rooms.

    The corridor counts as a room (``"hallway"``); a stairwell, when asked for, takes
    the west end of the south band on every storey.

    Args:
        rng: generator of every draw.
        lx: the storey's length along x, metres.
        ly: the storey's depth along y, metres.
        storey: the storey's index (rooms are tagged with it).
        num_rooms: about how many rooms, the corridor included.
        stairwell: reserve the stairwell rectangle (two-storey houses).
        multi: the storey belongs to a two-storey house (other room types per storey).
    """
    plan = Plan(storey)
    wc = float(rng.uniform(*CORRIDOR_WIDTH))
    two_bands = ly >= 2 * MIN_ROOM + 0.6 + wc + (0.5 if stairwell else 0.0)
    if two_bands:
        lo = max(MIN_ROOM + 0.3, STAIRWELL_SIZE[1] if stairwell else 0.0)
        yc = float(rng.uniform(lo, ly - wc - MIN_ROOM - 0.3))
        bands = [(0.0, yc), (yc + wc, ly)]
        corridor = (0.0, yc, lx, yc + wc)
    else:
        yc = ly - wc
        bands = [(0.0, yc)]
        corridor = (0.0, yc, lx, ly)
    plan.rooms.append(Room("hallway", corridor, storey))
    n_band = max(2, num_rooms - 1 - (1 if stairwell else 0))
    closets = int(rng.random() < 0.7) + int(n_band >= 6 and rng.random() < 0.5)
    n_band -= closets
    band_rooms: list[int] = []
    for bi, (y0, y1) in enumerate(bands):
        x0 = 0.0
        if stairwell and bi == 0:
            plan.rooms.append(Room("stairwell", (0.0, y0, STAIRWELL_SIZE[0], y1), storey))
            x0 = STAIRWELL_SIZE[0]
        share = n_band // len(bands) + (1 if bi < n_band % len(bands) else 0)
        c = closets if bi == len(bands) - 1 else 0
        span = lx - x0
        share = max(1, min(share, int(span // MIN_ROOM)))
        c = min(c, int(max(0.0, span - share * MIN_ROOM) // CLOSET_WIDTH[1]))
        for a, b, is_closet in _split_band(rng, x0, lx, share, c):
            plan.rooms.append(Room("closet" if is_closet else "", (a, y0, b, y1), storey))
            if not is_closet:
                band_rooms.append(len(plan.rooms) - 1)
    kinds = _assign_kinds(rng, [plan.rooms[i].area for i in band_rooms], storey, multi)
    for i, k in zip(band_rooms, kinds, strict=True):
        plan.rooms[i] = Room(k, plan.rooms[i].rect, storey)
    _connect(rng, plan)
    return plan


def shared_edge(a: Room, b: Room) -> tuple[str, float, float, float] | None:
    """Return (axis, line, lo, hi) of the wall two rooms share, or None."""
    ax0, ay0, ax1, ay1 = a.rect
    bx0, by0, bx1, by1 = b.rect
    for line_a, line_b, axis in ((ay1, by0, "x"), (ay0, by1, "x"), (ax1, bx0, "y"),
                                 (ax0, bx1, "y")):
        if abs(line_a - line_b) < 1e-9:
            lo, hi = ((max(ax0, bx0), min(ax1, bx1)) if axis == "x"
                      else (max(ay0, by0), min(ay1, by1)))
            if hi - lo > 1e-9:
                return axis, line_a, lo, hi
    return None


def _door(rng, lo: float, hi: float, width: float) -> tuple[float, float]:
    margin = min(0.1, max(0.05, (hi - lo - width) / 2))
    width = min(width, hi - lo - 2 * margin)
    start = lo + margin + float(rng.random()) * max(0.0, hi - lo - 2 * margin - width)
    return start, start + width


def _connect(rng, plan: Plan) -> None:
    """Doorways from every room to the corridor, wide openings between living spaces."""
    hall = 0
    open_kinds = {"living room", "kitchen", "dining room"}
    for i, room in enumerate(plan.rooms[1:], start=1):
        edge = shared_edge(room, plan.rooms[hall])
        if edge is None:
            continue
        axis, line, lo, hi = edge
        width = float(rng.uniform(*DOOR_WIDTH)) if room.kind != "closet" else 0.8
        if room.kind == "stairwell":
            lo = max(lo, hi - 1.6)  # the doorway faces the aisle beside the stairs
        plan.openings.append(Opening(i, hall, axis, line, _door(rng, lo, hi, width), 2.1))
    for i in range(1, len(plan.rooms)):
        for j in range(i + 1, len(plan.rooms)):
            a, b = plan.rooms[i], plan.rooms[j]
            edge = shared_edge(a, b)
            if edge is None:
                continue
            axis, line, lo, hi = edge
            if a.kind in open_kinds and b.kind in open_kinds and hi - lo > 1.8 \
                    and rng.random() < 0.8:
                width = float(rng.uniform(1.2, min(2.4, hi - lo - 0.4)))
                lintel = None if rng.random() < 0.4 else 2.3
                plan.openings.append(Opening(i, j, axis, line, _door(rng, lo, hi, width), lintel))
            elif {a.kind, b.kind} == {"bedroom", "bathroom"} and rng.random() < 0.3:
                width = float(rng.uniform(*DOOR_WIDTH))
                plan.openings.append(Opening(i, j, axis, line, _door(rng, lo, hi, width), 2.1))
