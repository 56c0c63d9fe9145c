"""Object categories of the ObjectNav task (SemExp's 15 mapped categories).

Semantic ids used everywhere in torchnav (renderer ground truth, detectors, maps):

* ``0 .. 14``: the categories of :data:`CATEGORIES`, the first six of which are goals;
* :data:`OTHER` (15): furniture outside the 15 categories (shelves, wardrobes, counters);
* :data:`BACKGROUND` (16): structure (walls, floors, ceilings, stairs).

Ids below :data:`NUM_SEMANTIC_CHANNELS` map one-to-one onto the semantic map channels.

>>> CATEGORIES[GOAL_CATEGORIES[0]]
'chair'
>>> category_id("tv")
5
"""

from __future__ import annotations

CATEGORIES: tuple[str, ...] = (
    "chair",
    "couch",
    "potted plant",
    "bed",
    "toilet",
    "tv",
    "dining table",
    "oven",
    "sink",
    "refrigerator",
    "book",
    "clock",
    "vase",
    "cup",
    "bottle",
)
GOAL_CATEGORIES: tuple[int, ...] = (0, 1, 2, 3, 4, 5)
NUM_CATEGORIES = len(CATEGORIES)
OTHER = NUM_CATEGORIES
BACKGROUND = NUM_CATEGORIES + 1
NUM_SEMANTIC_CHANNELS = NUM_CATEGORIES + 1


def category_id(name: str) -> int:
    """Return the semantic id of a category name; raise naming the allowed names."""
    try:
        return CATEGORIES.index(name)
    except ValueError:
        raise ValueError(
            f"object_category={name!r} is not a torchnav category; allowed: {list(CATEGORIES)}"
        ) from None


def goal_index(name: str) -> int:
    """Return the goal index (0..5) of a goal category name."""
    cid = category_id(name)
    if cid not in GOAL_CATEGORIES:
        goals = [CATEGORIES[i] for i in GOAL_CATEGORIES]
        raise ValueError(f"object_category={name!r} is not a goal category; allowed: {goals}")
    return GOAL_CATEGORIES.index(cid)
