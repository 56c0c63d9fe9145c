"""The scene model: a house as a list of vertical prisms (boxes and cylinders).

Every solid in a torchnav house is a *vertical prism*: an axis-aligned box or an
upright cylinder with a footprint in the (x, y) plane and a height range [z0, z1].
Walls, floor and ceiling slabs, stair steps and every part of every object are such
prisms, so one exact ray/prism test renders the whole house. World frame: x east,
y north, z up (metres); yaw is measured counter-clockwise from +x.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from torchnav.categories import BACKGROUND

BOX = 0
CYLINDER = 1

# procedural textures understood by the renderer
PLAIN, PLANKS, TILES, FABRIC, STRIPES = 0, 1, 2, 3, 4
TEXTURES = ("plain", "planks", "tiles", "fabric", "stripes")


@dataclass(frozen=True)
class Primitives:
    """Struct-of-arrays of P prisms (numpy, float64 geometry).

    ``half`` holds box half extents; for a cylinder both entries are its radius.
    ``walkable`` marks surfaces the agent stands on (floor slabs, stair steps) and
    ``storeys`` is a bit mask of the storeys whose walking surface they belong to.

    Attributes:
        kind: (P,) int64, ``BOX`` or ``CYLINDER``.
        center: (P, 2) float64 footprint centre (x, y), metres.
        half: (P, 2) float64 half extents (x, y), metres; a cylinder's radius twice.
        z: (P, 2) float64 height range (z0, z1), metres.
        color: (P, 3) float64 RGB in [0, 1].
        texture: (P,) int64 index into ``TEXTURES``.
        texture_scale: (P,) float64 metres per pattern period.
        semantic: (P,) int64 ``torchnav.categories`` ids (``BACKGROUND``: structure).
        instance: (P,) int64 object instance ids, 0 for structure.
        walkable: (P,) bool, a surface the agent stands on.
        storeys: (P,) int64 bit mask of the storeys a walkable prism belongs to.

    Examples:
        >>> b = PrimitiveList()
        >>> b.cylinder((1.0, 2.0), 0.3, (0.0, 0.5), color=(0.2, 0.6, 0.2))
        0
        >>> prims = b.build()
        >>> prims.kind.tolist(), prims.half.tolist()
        ([1], [[0.3, 0.3]])
        >>> prims.fingerprint() == b.build().fingerprint()
        True
    """

    kind: np.ndarray  # (P,) int64, BOX or CYLINDER
    center: np.ndarray  # (P, 2) float64
    half: np.ndarray  # (P, 2) float64
    z: np.ndarray  # (P, 2) float64: z0, z1
    color: np.ndarray  # (P, 3) float64 in [0, 1]
    texture: np.ndarray  # (P,) int64, index into TEXTURES
    texture_scale: np.ndarray  # (P,) float64, metres per pattern period
    semantic: np.ndarray  # (P,) int64, torchnav.categories ids
    instance: np.ndarray  # (P,) int64, 0 = structure
    walkable: np.ndarray  # (P,) bool
    storeys: np.ndarray  # (P,) int64 bit mask

    @property
    def num(self) -> int:
        return int(self.kind.shape[0])

    def fingerprint(self) -> str:
        """Return a SHA-256 over every field: equal iff the scenes are bit-identical."""
        h = hashlib.sha256()
        for name in self.__dataclass_fields__:
            arr = np.ascontiguousarray(getattr(self, name))
            h.update(name.encode())
            h.update(str(arr.dtype).encode())
            h.update(arr.tobytes())
        return h.hexdigest()


@dataclass
class PrimitiveList:
    """Incremental builder of :class:`Primitives` (one row per prism).

    Args:
        rows: rows added so far (kind, cx, cy, hx, hy, z0, z1, r, g, b, texture,
            texture_scale, semantic, instance, walkable, storeys); usually left empty.

    Examples:
        >>> b = PrimitiveList()
        >>> b.box((0.0, 0.0), (1.0, 0.5), (0.0, 2.0), color=(0.5, 0.5, 0.5))
        0
        >>> b.build().num
        1
    """

    rows: list[tuple] = field(default_factory=list)

    def box(
        self,
        center: tuple[float, float],
        half: tuple[float, float],
        z: tuple[float, float],
        color: tuple[float, float, float],
        texture: int = PLAIN,
        texture_scale: float = 1.0,
        semantic: int = BACKGROUND,
        instance: int = 0,
        walkable: bool = False,
        storeys: int = 0,
    ) -> int:
        """Append an axis-aligned box; return its row index."""
        return self._add(BOX, center, half, z, color, texture, texture_scale, semantic,
                         instance, walkable, storeys)

    def cylinder(
        self,
        center: tuple[float, float],
        radius: float,
        z: tuple[float, float],
        color: tuple[float, float, float],
        texture: int = PLAIN,
        texture_scale: float = 1.0,
        semantic: int = BACKGROUND,
        instance: int = 0,
    ) -> int:
        """Append an upright cylinder; return its row index."""
        return self._add(CYLINDER, center, (radius, radius), z, color, texture, texture_scale,
                         semantic, instance, False, 0)

    def _add(self, kind, center, half, z, color, texture, texture_scale, semantic, instance,
             walkable, storeys) -> int:
        if not (half[0] > 0 and half[1] > 0 and z[1] > z[0]):
            raise ValueError(f"degenerate prism: half={half}, z={z}")
        self.rows.append((kind, *center, *half, *z, *color, texture, texture_scale, semantic,
                          instance, walkable, storeys))
        return len(self.rows) - 1

    def build(self) -> Primitives:
        a = np.array(self.rows, dtype=np.float64).reshape(-1, 16)
        return Primitives(
            kind=a[:, 0].astype(np.int64),
            center=a[:, 1:3].copy(),
            half=a[:, 3:5].copy(),
            z=a[:, 5:7].copy(),
            color=np.clip(a[:, 7:10], 0.0, 1.0),
            texture=a[:, 10].astype(np.int64),
            texture_scale=a[:, 11].copy(),
            semantic=a[:, 12].astype(np.int64),
            instance=a[:, 13].astype(np.int64),
            walkable=a[:, 14].astype(bool),
            storeys=a[:, 15].astype(np.int64),
        )


@dataclass(frozen=True)
class Room:
    """A rectangular room of a storey; ``rect`` is (x0, y0, x1, y1) in metres.

    Attributes:
        kind: room type (``"hallway"``, ``"living room"``, ``"bedroom"``, ``"kitchen"``,
            ``"dining room"``, ``"bathroom"``, ``"closet"`` or ``"stairwell"``).
        rect: (x0, y0, x1, y1), metres, wall centre lines.
        storey: the storey's index (0 is the ground floor).

    Examples:
        >>> Room("kitchen", (0.0, 0.0, 3.0, 2.5), storey=0).area
        7.5
    """

    kind: str
    rect: tuple[float, float, float, float]
    storey: int

    @property
    def area(self) -> float:
        x0, y0, x1, y1 = self.rect
        return (x1 - x0) * (y1 - y0)


@dataclass(frozen=True)
class ObjectInstance:
    """One object: its semantic id, storey, room index and 3-D bounding box.

    Attributes:
        instance_id: the object's instance id (>= 1, as in the rendered ``instance_gt``).
        semantic: its ``torchnav.categories`` id (``OTHER`` for other furniture).
        storey: the storey it stands on.
        room: index of its room in :attr:`House.rooms`.
        bbox: (x0, y0, x1, y1, z0, z1) world bounding box of its prisms, metres.

    Examples:
        >>> from torchnav.sim.house import generate_house
        >>> obj = generate_house(3).objects[0]
        >>> obj.instance_id, obj.bbox[0] < obj.bbox[2] and obj.bbox[4] < obj.bbox[5]
        (1, True)
    """

    instance_id: int
    semantic: int
    storey: int
    room: int
    bbox: tuple[float, float, float, float, float, float]  # x0, y0, x1, y1, z0, z1


@dataclass(frozen=True)
class Door:
    """An opening between two rooms (or a room and the stairwell) of one storey.

    Attributes:
        storey: the storey of the opening.
        rooms: indices of the two rooms in :attr:`House.rooms`.
        center: world (x, y) of the opening's middle, metres.
        width: the opening's width along the wall, metres.
        axis: ``"x"``: the wall runs along x (the door is crossed along y); ``"y"``
            likewise.

    Examples:
        >>> from torchnav.sim.house import generate_house
        >>> h = generate_house(3)
        >>> door = h.doors[0]
        >>> h.rooms[door.rooms[1]].kind, door.axis, float(door.width) >= 0.8
        ('hallway', 'x', True)
    """

    storey: int
    rooms: tuple[int, int]
    center: tuple[float, float]
    width: float
    axis: str  # "x": the wall runs along x (door crossed along y), "y" likewise


@dataclass(frozen=True)
class House:
    """A generated house: prisms plus the semantic layout that produced them.

    ``storeys`` lists (floor_z, ceiling_z) per storey; ``holes`` are stairwell openings
    (x0, y0, x1, y1) in the slab between storeys.

    Attributes:
        scene_id: the canonical id that regenerates the house.
        seed: the generator seed.
        primitives: every prism of the house.
        storeys: (floor_z, ceiling_z) per storey, metres.
        rooms: the rooms of all storeys.
        objects: the object instances of all storeys.
        doors: the openings between rooms.
        holes: stairwell openings (x0, y0, x1, y1) in the slab between storeys.
        bounds: (x0, y0, x1, y1) of the house's footprint, metres.
        appearance: the appearance domain (``"A"`` or ``"B"``).

    Examples:
        >>> from torchnav.sim.house import generate_house
        >>> h = generate_house(3, storeys=2)
        >>> h.scene_id, h.num_storeys, len(h.holes)
        ('tn2-s000003-f2-A', 2, 1)
        >>> 4 in h.categories_on_storey(0) | h.categories_on_storey(1)  # a toilet
        True
    """

    scene_id: str
    seed: int
    primitives: Primitives
    storeys: tuple[tuple[float, float], ...]
    rooms: tuple[Room, ...]
    objects: tuple[ObjectInstance, ...]
    doors: tuple[Door, ...]
    holes: tuple[tuple[float, float, float, float], ...]
    bounds: tuple[float, float, float, float]
    appearance: str = "A"

    @property
    def num_storeys(self) -> int:
        return len(self.storeys)

    def categories_on_storey(self, storey: int) -> set[int]:
        """Return the semantic ids of objects present on a storey."""
        return {o.semantic for o in self.objects if o.storey == storey}
