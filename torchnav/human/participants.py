"""Per-participant trajectory files under the results folder, written atomically.

Layout: ``<root>/<mode>/<participant>/<episode>.json`` for each finished episode and
``<root>/<mode>/<participant>/active.json`` for the episode being played (its actions
so far, so that a closed browser or a restarted server continues it). Every file is
written to a temporary name in the same folder, flushed and renamed over the target,
so a crash never leaves a torn record. Participant ids are normalised (surrounding
spaces dropped, lower case) and checked against a strict pattern, episode keys too, and
every path is verified to lie inside ``root``. ``<root>/participants.json`` holds the ids
the experimenter registered (``serve --participants a,b,c``); once it exists, only those
ids may play the evaluation.

>>> normalize_participant_id("  Ann-07 ")
'ann-07'
>>> normalize_participant_id("../etc")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: participant id '../etc': use 1-64 letters, digits, ...
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path

__all__ = ["MODES", "ParticipantStore", "atomic_write_json", "list_participants",
           "normalize_participant_id", "register_participants", "registered_participants",
           "sanitize_participant_id"]

MODES = ("practice", "evaluation")
_ID = re.compile(r"[a-z0-9][a-z0-9_.\-]{0,63}")
_KEY = re.compile(r"[a-z][0-9]{1,9}")  # episode keys: e<index> (evaluation), p<k> (practice)
_ACTIVE = "active.json"
_REGISTERED = "participants.json"


def sanitize_participant_id(value: object) -> str:
    """Return ``value`` if it is a safe, normalised participant id, else raise ``ValueError``.

    Safe ids are 1-64 characters of ``[a-z0-9_.-]`` starting with a letter or digit,
    so they can never name a parent folder, an absolute path or a hidden file.

    >>> sanitize_participant_id("p-07")
    'p-07'
    """
    if not isinstance(value, str) or not _ID.fullmatch(value):
        raise ValueError(f"participant id {value!r}: use 1-64 letters, digits, '_', '-' or "
                         "'.', starting with a letter or digit (case is ignored)")
    return value


def normalize_participant_id(value: object) -> str:
    """The id as stored: surrounding spaces dropped, lower case, then checked.

    So ``"Ann"``, ``"ann "`` and ``"ANN"`` are one participant.

    >>> normalize_participant_id("P-07")
    'p-07'
    """
    return sanitize_participant_id(value.strip().lower() if isinstance(value, str) else value)


def registered_participants(root: str | Path) -> frozenset[str] | None:
    """The registered ids of the study under ``root``; ``None`` if none were registered.

    >>> import tempfile
    >>> root = tempfile.mkdtemp()
    >>> registered_participants(root) is None
    True
    >>> sorted(register_participants(root, ["Ann", "bob"]))
    ['ann', 'bob']
    >>> sorted(registered_participants(root))
    ['ann', 'bob']
    """
    path = Path(root) / _REGISTERED
    if not path.exists():
        return None
    try:
        ids = json.loads(path.read_text())["registered"]
        return frozenset(normalize_participant_id(p) for p in ids)
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{path}: not a list of registered participant ids ({e}); fix or "
                         "delete it and register them again with serve --participants") from None


def register_participants(root: str | Path, ids: list[str]) -> frozenset[str]:
    """Add ``ids`` (normalised) to the study's registered ids; return all of them."""
    new = {normalize_participant_id(p) for p in ids}
    if not new:
        raise ValueError("participants: no id given (expected a comma-separated list)")
    known = registered_participants(root) or frozenset()
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    atomic_write_json(root / _REGISTERED, {"registered": sorted(known | new)})
    return known | new


def atomic_write_json(path: Path, data: object) -> None:
    """Write ``data`` as JSON to ``path`` through a flushed temporary file and a rename."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".json")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class ParticipantStore:
    """Finished-episode records and the active episode of one participant in one mode.

    Args:
        root: the results folder.
        mode: ``"practice"`` or ``"evaluation"``.
        participant: the participant's id (see :func:`normalize_participant_id`).

    Examples:
        >>> import tempfile
        >>> store = ParticipantStore(tempfile.mkdtemp(), "evaluation", "alice")
        >>> store.write_record("e3", {"steps": 4})
        >>> store.played(), store.record("e3")
        ({'e3'}, {'steps': 4})
        >>> store.write_active("e5", [1, 1, 2]); store.active()
        {'key': 'e5', 'actions': [1, 1, 2]}
    """

    def __init__(self, root: str | Path, mode: str, participant: str):
        if mode not in MODES:
            raise ValueError(f"mode {mode!r}: must be one of {MODES}")
        self.root = Path(root).resolve()
        self.participant = normalize_participant_id(participant)
        self.dir = (self.root / mode / self.participant).resolve()
        if not self.dir.is_relative_to(self.root):  # defence in depth: the id is checked
            raise ValueError(f"participant id {participant!r} leaves the results folder")
        self.mode = mode

    def _path(self, key: str) -> Path:
        if not _KEY.fullmatch(key):
            raise ValueError(f"episode key {key!r}: expected a letter and 1-9 digits")
        return self.dir / f"{key}.json"

    def played(self) -> set[str]:
        """Keys of the episodes this participant finished."""
        if not self.dir.is_dir():
            return set()
        return {p.stem for p in self.dir.glob("*.json") if _KEY.fullmatch(p.stem)}

    def record(self, key: str) -> dict:
        """The stored record of a finished episode; a damaged file raises ``ValueError``."""
        path = self._path(key)
        try:
            data = json.loads(path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as e:
            raise ValueError(f"{path}: damaged trajectory record (not JSON: {e}); move it "
                             "aside to score the others") from None
        if not isinstance(data, dict):
            raise ValueError(f"{path}: damaged trajectory record (a JSON "
                             f"{type(data).__name__}, not an object); move it aside")
        return data

    def records(self) -> list[dict]:
        """All finished records, ordered by episode key number."""
        return [self.record(k) for k in sorted(self.played(), key=lambda k: int(k[1:]))]

    def write_record(self, key: str, record: dict) -> None:
        """Store a finished episode and drop the active-episode file."""
        path = self._path(key)
        self.dir.mkdir(parents=True, exist_ok=True)
        atomic_write_json(path, record)
        (self.dir / _ACTIVE).unlink(missing_ok=True)

    def active(self) -> dict | None:
        """The episode in progress (``{"key": ..., "actions": [...]}``), if any."""
        path = self.dir / _ACTIVE
        if not path.exists():
            return None
        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError:
            return None  # cannot happen with atomic writes; treat as no active episode
        return data if isinstance(data, dict) and "key" in data else None

    def write_active(self, key: str, actions: list[int]) -> None:
        """Remember the episode in progress and the actions taken in it so far."""
        self._path(key)  # validates the key
        self.dir.mkdir(parents=True, exist_ok=True)
        atomic_write_json(self.dir / _ACTIVE, {"key": key, "actions": list(actions)})


def list_participants(root: str | Path, mode: str) -> list[str]:
    """Sorted ids of the participants with a folder under ``root/mode``."""
    base = Path(root) / mode
    if not base.is_dir():
        return []
    return sorted(p.name for p in base.iterdir() if p.is_dir() and _ID.fullmatch(p.name))
