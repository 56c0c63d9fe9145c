"""Appearance domains: colour palettes and textures of rooms and objects.

Domain ``"A"`` is the default look of the benchmark; domain ``"B"`` re-colours and
re-textures every room and object family (the "other dataset" a detector may have
been trained on). Look-alike families share colours on purpose: bed covers, couch
and chair fabrics draw from one pool, so a detector can genuinely confuse them.

>>> pal = palette("A")
>>> len(pal.fabric) > 3
True
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass

import numpy as np

from torchnav.sim.scene import FABRIC, PLAIN, PLANKS, STRIPES, TILES

RGB = tuple[float, float, float]


def _hex(*codes: str) -> tuple[RGB, ...]:
    return tuple(tuple(int(c[i:i + 2], 16) / 255 for i in (0, 2, 4)) for c in codes)


@dataclass(frozen=True)
class Palette:
    """Colour pools of one appearance domain.

    Colours are RGB triples in [0, 1]; textures are ``torchnav.sim.scene`` texture ids.

    Attributes:
        wall: wall colours (one drawn per room).
        wall_textures: wall textures (one drawn per room).
        floor_by_room: room kind -> (colour, texture) choices of its floor.
        ceiling: the ceiling colour.
        wood: wood colours (frames, legs, tables, shelves).
        fabric: fabric colours, shared by beds, couches and chairs.
        white: whites (porcelain, pillows, appliances).
        metal: metal colours (appliances, tv frames, handles).
        green: foliage colours of potted plants.
        terracotta: plant pot colours.
        ceramic: colours of vases and cups (and, with ``fabric``, of books).
        glass: bottle colours.
        screen: dark colours of tv screens and oven glass.
        fabric_texture: the texture of upholstery and bed covers.

    Examples:
        >>> from torchnav.sim.scene import FABRIC, STRIPES
        >>> palette("A").fabric_texture == FABRIC, palette("B").fabric_texture == STRIPES
        (True, True)
        >>> sorted(palette("A").floor_by_room) == sorted(palette("B").floor_by_room)
        True
    """

    wall: tuple[RGB, ...]
    wall_textures: tuple[int, ...]
    floor_by_room: dict[str, tuple[tuple[RGB, int], ...]]
    ceiling: RGB
    wood: tuple[RGB, ...]
    fabric: tuple[RGB, ...]
    white: tuple[RGB, ...]
    metal: tuple[RGB, ...]
    green: tuple[RGB, ...]
    terracotta: tuple[RGB, ...]
    ceramic: tuple[RGB, ...]
    glass: tuple[RGB, ...]
    screen: tuple[RGB, ...]
    fabric_texture: int


_WOOD_FLOORS = _hex("a0764a", "8a5a34", "c09a6b", "6e4a2e")
_TILE_FLOORS = _hex("d8d8d0", "b9c4c9", "e6dccb", "9aa3a8")
_CARPETS = _hex("7a6f63", "5f6b78", "8c7d6a", "6b5b6e")


def _floors(wood, tiles, carpet, wood_tex=PLANKS, tile_tex=TILES, carpet_tex=FABRIC):
    w = tuple((c, wood_tex) for c in wood)
    t = tuple((c, tile_tex) for c in tiles)
    c = tuple((c, carpet_tex) for c in carpet)
    return {
        "bedroom": w + c, "living room": w + c, "dining room": w, "hallway": w + t,
        "kitchen": t, "bathroom": t, "closet": w + c, "stairwell": w + t,
    }


_DOMAINS = {
    "A": Palette(
        wall=_hex("e8e2d6", "d9d4c7", "c9d3cf", "e3d5c0", "cfc8d8", "f0ece2", "b8c2b0"),
        wall_textures=(PLAIN, PLAIN, STRIPES),
        floor_by_room=_floors(_WOOD_FLOORS, _TILE_FLOORS, _CARPETS),
        ceiling=(0.93, 0.93, 0.91),
        wood=_hex("8b5a2b", "a0522d", "6b4226", "c19a6b", "5c4033"),
        fabric=_hex("6d7b8d", "8b3a3a", "4f6d5a", "b8a88a", "3e4a61", "9c7a5b", "7a4e6b"),
        white=_hex("f2f2f0", "e8ece8", "fafaf5"),
        metal=_hex("a8acb0", "c0c4c8", "8d9196"),
        green=_hex("3c7a3c", "2f6b3f", "4c8c2f", "567d46"),
        terracotta=_hex("b5653b", "9c5a3c", "c47a53"),
        ceramic=_hex("2e5e8c", "c9b18a", "8c2e4a", "e0e0d8", "3b8c7a"),
        glass=_hex("2f6b3a", "6b4a1f", "8fb0c0"),
        screen=_hex("101418", "15181d"),
        fabric_texture=FABRIC,
    ),
    "B": Palette(
        wall=_hex("f4d6d6", "d6e4f4", "fff1b8", "d8f0d0", "ffffff", "e0c8f0"),
        wall_textures=(STRIPES, TILES, PLAIN),
        floor_by_room=_floors(_hex("d9b98c", "4a3020"), _hex("f0f0f0", "303848"),
                              _hex("a03c3c", "3c5aa0"), wood_tex=TILES, carpet_tex=PLANKS),
        ceiling=(0.98, 0.97, 0.92),
        wood=_hex("e0c090", "403020", "b07040"),
        fabric=_hex("d04040", "40a0d0", "e0c040", "50b050", "f0f0f0", "202020"),
        white=_hex("e8e0f0", "fff8e0"),
        metal=_hex("303030", "d4af37"),
        green=_hex("80c040", "206040"),
        terracotta=_hex("f0f0f0", "303030"),
        ceramic=_hex("f08080", "80f080", "8080f0"),
        glass=_hex("c0e0f0", "f0c0e0"),
        screen=_hex("202840", "282020"),
        fabric_texture=STRIPES,
    ),
}
APPEARANCES = tuple(_DOMAINS)


def palette(appearance: str) -> Palette:
    """Return the palette of an appearance domain, naming the allowed ones on error."""
    if appearance not in _DOMAINS:
        raise ValueError(f"appearance={appearance!r} is unknown; allowed: {list(APPEARANCES)}")
    return _DOMAINS[appearance]


def jitter(rng: np.random.Generator, color: RGB, amount: float = 0.06) -> RGB:
    """Return a per-instance variation of ``color`` (small HSV shifts)."""
    h, s, v = colorsys.rgb_to_hsv(*color)
    h = (h + rng.uniform(-amount, amount) * 0.3) % 1.0
    s = float(np.clip(s + rng.uniform(-amount, amount), 0.0, 1.0))
    v = float(np.clip(v + rng.uniform(-amount, amount), 0.0, 1.0))
    return colorsys.hsv_to_rgb(h, s, v)


def pick(rng: np.random.Generator, pool: tuple[RGB, ...], amount: float = 0.06) -> RGB:
    """Return a jittered colour drawn from ``pool``."""
    return jitter(rng, pool[int(rng.integers(len(pool)))], amount)
