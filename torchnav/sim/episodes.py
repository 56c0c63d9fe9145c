"""ObjectNav episodes in Habitat's json.gz format, and splits shipped with torchnav.

Habitat is y-up with the agent facing -z; torchnav is z-up with yaw 0 facing +x. A
torchnav point (x, y, z) is Habitat's ``[x, z, -y]`` and a yaw is the rotation
``theta = yaw - pi/2`` about Habitat's +y axis, stored as the quaternion
``[0, sin(theta/2), 0, cos(theta/2)]`` (x, y, z, w order, as in Habitat's files).
"""

from __future__ import annotations

import gzip
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from torchnav.categories import CATEGORIES, GOAL_CATEGORIES, goal_index
from torchnav.sim.geodesic import SUCCESS_RULES

SPLITS = ("train", "val", "val_mini", "multifloor_val", "test")
FORMAT_VERSION = 1
MAX_COORDINATE = 1e4  # metres: a start farther out than this is no house's


def habitat_position(x: float, y: float, z: float) -> list[float]:
    """Return the Habitat (y-up) coordinates of a torchnav point."""
    return [x, z, -y]


def habitat_rotation(yaw: float) -> list[float]:
    """Return Habitat's [x, y, z, w] quaternion of a torchnav yaw."""
    theta = yaw - math.pi / 2
    return [0.0, math.sin(theta / 2), 0.0, math.cos(theta / 2)]


def yaw_from_habitat(q: list[float]) -> float:
    """Return the torchnav yaw in (-pi, pi] of a Habitat rotation about +y."""
    qx, qy, qz, qw = q
    if abs(qx) > 1e-6 or abs(qz) > 1e-6:
        raise ValueError(f"start_rotation={q} is not a rotation about the vertical axis")
    yaw = 2 * math.atan2(qy, qw) + math.pi / 2
    return math.atan2(math.sin(yaw), math.cos(yaw))


@dataclass(frozen=True)
class Episode:
    """One ObjectNav episode in torchnav's frame (position x, y, floor height z).

    Attributes:
        episode_id: the episode's id in its split.
        scene_id: scene id of the house (regenerates it, see
            :func:`torchnav.sim.house.scene_id`).
        start_position: start (x, y, z) in metres; z is the floor height there.
        start_yaw: start heading in radians, 0 facing +x, counter-clockwise (finite).
        object_category: goal category name, one of the six goal categories.
        floor_id: storey of the start and of the goal (0 is the ground floor).
        geodesic_distance: geodesic metres from the start to the success region.

    Examples:
        >>> ep = Episode("0", "tn2-s000003-f1-A", (1.0, 2.0, 0.0), 0.5, "chair", 0, 3.2)
        >>> back = Episode.from_habitat(ep.to_habitat())
        >>> round(back.start_yaw, 6), back.start_position
        (0.5, (1.0, 2.0, 0.0))
    """

    episode_id: str
    scene_id: str
    start_position: tuple[float, float, float]
    start_yaw: float
    object_category: str
    floor_id: int
    geodesic_distance: float

    def __post_init__(self) -> None:
        values = (*self.start_position, self.start_yaw, self.geodesic_distance)
        if len(self.start_position) != 3 or not all(math.isfinite(v) for v in values):
            raise ValueError(f"episode {self.episode_id}: start_position={self.start_position}, "
                             f"start_yaw={self.start_yaw}, geodesic_distance="
                             f"{self.geodesic_distance} must be finite (no NaN poses)")

    @property
    def goal(self) -> int:
        """Goal index 0..5 (into categories.GOAL_CATEGORIES)."""
        return goal_index(self.object_category)

    def to_habitat(self) -> dict:
        x, y, z = self.start_position
        return {
            "episode_id": self.episode_id,
            "scene_id": self.scene_id,
            "start_position": habitat_position(x, y, z),
            "start_rotation": habitat_rotation(self.start_yaw),
            "object_category": self.object_category,
            "floor_id": self.floor_id,
            "info": {"geodesic_distance": self.geodesic_distance},
            "goals": [],
        }

    @classmethod
    def from_habitat(cls, d: dict, where: str = "episode") -> Episode:
        """Parse one Habitat episode dict; errors name the bad field."""
        required = ("episode_id", "scene_id", "start_position", "start_rotation",
                    "object_category", "floor_id", "info")
        for key in required:
            if key not in d:
                raise ValueError(f"{where}: missing field {key!r} (required: {list(required)})")
        pos = d["start_position"]
        if not (isinstance(pos, list) and len(pos) == 3 and all(
                isinstance(v, (int, float)) and abs(v) <= MAX_COORDINATE for v in pos)):
            raise ValueError(f"{where}: start_position={pos!r} must be 3 numbers within "
                             f"+-{MAX_COORDINATE:g} m")
        rot = d["start_rotation"]
        if not (isinstance(rot, list) and len(rot) == 4 and all(
                isinstance(v, (int, float)) and math.isfinite(v) for v in rot)):
            raise ValueError(f"{where}: start_rotation={rot!r} must be 4 finite numbers")
        goals = [CATEGORIES[i] for i in GOAL_CATEGORIES]
        if d["object_category"] not in goals:
            raise ValueError(f"{where}: object_category={d['object_category']!r}; "
                             f"allowed: {goals}")
        geo = d["info"].get("geodesic_distance") if isinstance(d["info"], dict) else None
        if not isinstance(geo, (int, float)) or not math.isfinite(geo) or geo < 0:
            raise ValueError(f"{where}: info.geodesic_distance={geo!r} must be a finite "
                             "non-negative number")
        if not isinstance(d["floor_id"], int) or d["floor_id"] < 0:
            raise ValueError(f"{where}: floor_id={d['floor_id']!r} must be an integer >= 0")
        hx, hy, hz = (float(v) for v in pos)
        return cls(str(d["episode_id"]), str(d["scene_id"]), (hx, -hz, hy),
                   yaw_from_habitat([float(v) for v in rot]), d["object_category"],
                   d["floor_id"], float(geo))


@dataclass(frozen=True)
class SplitFile:
    """A loaded split: its episodes and the scenes (id -> fingerprint) it uses.

    Attributes:
        name: the split's name (``torchnav.split`` in the file, else the file's stem).
        episodes: the split's episodes, in file order.
        scenes: scene id -> primitives fingerprint ("" where the file names none).
        success_rule: the success rule the episodes' ``geodesic_distance`` is measured
            under (one of :data:`~torchnav.sim.geodesic.SUCCESS_RULES`).

    Examples:
        >>> split = load_split("val_mini")
        >>> split.name, split.success_rule
        ('val_mini', 'geodesic')
        >>> {e.scene_id for e in split.episodes} <= set(split.scenes)
        True
    """

    name: str
    episodes: tuple[Episode, ...]
    scenes: dict[str, str]
    success_rule: str


def write_split(path: Path, name: str, episodes: list[Episode], scenes: dict[str, str],
                success_rule: str = "geodesic") -> None:
    """Write a split as Habitat-style json.gz (atomically)."""
    doc = {
        "episodes": [e.to_habitat() for e in episodes],
        "category_to_task_category_id": {CATEGORIES[i]: k for k, i in enumerate(GOAL_CATEGORIES)},
        "torchnav": {"format_version": FORMAT_VERSION, "split": name, "scenes": scenes,
                     "success_rule": success_rule},
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    with gzip.GzipFile(tmp, "wb", mtime=0) as f:
        f.write(json.dumps(doc, indent=None, sort_keys=True).encode())
    tmp.replace(path)


def read_split(path: Path | str) -> SplitFile:
    """Read a json.gz episode file; a malformed file raises ValueError naming the field."""
    path = Path(path)
    try:
        with gzip.open(path, "rb") as f:
            doc = json.loads(f.read())
    except (OSError, json.JSONDecodeError, EOFError) as e:
        raise ValueError(f"episode file {path}: not a valid json.gz file ({e})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("episodes"), list):
        raise ValueError(f"episode file {path}: missing list field 'episodes'")
    meta = doc.get("torchnav", {})
    if not isinstance(meta, dict) or not isinstance(meta.get("scenes", {}), dict):
        raise ValueError(f"episode file {path}: field 'torchnav.scenes' must be an object")
    eps = tuple(Episode.from_habitat(e, f"{path.name}: episodes[{i}]")
                for i, e in enumerate(doc["episodes"]))
    scenes = dict(meta.get("scenes", {}))
    for e in eps:
        scenes.setdefault(e.scene_id, "")
    rule = meta.get("success_rule", "geodesic")
    if rule not in SUCCESS_RULES:
        raise ValueError(f"episode file {path}: torchnav.success_rule={rule!r} is unknown; "
                         f"allowed: {list(SUCCESS_RULES)}")
    return SplitFile(str(meta.get("split", path.stem)), eps, scenes, rule)


def is_split_file(split: str) -> bool:
    """Return whether ``split`` names an episode file (``*.json.gz``) rather than a
    shipped split."""
    return str(split).endswith(".json.gz")


def split_name(split: str) -> str:
    """Return a short name of ``split``: the name of a shipped split, or an episode file's
    name without ``.json.gz`` (for output folders).

    >>> split_name("val"), split_name("/data/my_episodes.json.gz")
    ('val', 'my_episodes')
    """
    return Path(split).name.removesuffix(".json.gz") if is_split_file(split) else split


def split_path(name: str) -> Path:
    """Return the path of a split shipped with torchnav, or of an episode file."""
    if is_split_file(name):
        return Path(name)
    if name not in SPLITS:
        raise ValueError(f"split={name!r} is unknown; allowed: {list(SPLITS)} or a path to "
                         "an episode file (*.json.gz)")
    return Path(str(resources.files("torchnav") / "data" / "splits" / name / f"{name}.json.gz"))


def load_split(name: str) -> SplitFile:
    """Load a split shipped with torchnav (``train``, ``val``, ``val_mini``, ...), or the
    episode file at a path ending in ``.json.gz`` (Habitat's ObjectNav format, as
    ``recipes/make_splits.py`` writes it)."""
    path = split_path(name)
    if not path.exists():
        if is_split_file(name):
            raise FileNotFoundError(f"split={name!r}: no such episode file")
        raise FileNotFoundError(f"split={name!r}: {path} is missing; run "
                                "`python recipes/make_splits.py` to generate the splits")
    return read_split(path)
