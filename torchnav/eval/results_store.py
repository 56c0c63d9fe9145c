"""Evaluation results on disk: one JSON line per episode, resumable, never double-counted.

A run directory holds ``config.json`` (the run's configuration) and ``episodes.jsonl``.
Each finished episode is appended as one line and flushed to disk, so a killed run
loses at most the episodes in flight; a torn last line is dropped on reopening.
Reopening with another configuration is refused, naming the fields that differ; a
config's ``benchmark_version`` (the houses' generator version) gets its own message, so
results on other houses are never mixed in. A run directory is written by one process at
a time: a second process opening it while the first runs is refused (an advisory lock on
``lock``, released by the kernel when its holder ends, killed or not).
"""

from __future__ import annotations

import fcntl
import json
import os
import warnings
from pathlib import Path


def config_diff(old: dict, new: dict, prefix: str = "") -> list[str]:
    """Return one line per nested key whose value differs between two configs."""
    out = []
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k), new.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += config_diff(a, b, f"{prefix}{k}.")
        elif a != b:
            out.append(f"{prefix}{k}: {a!r} in the stored run, {b!r} now")
    return out


def stored_records(text: str) -> tuple[dict[int, dict], int, list[int]]:
    """Return ({episode_index: record}, characters kept, bad line numbers) of an
    ``episodes.jsonl`` text.

    Only a torn last line (no newline: a killed run's) is left out of the characters
    kept. A damaged line elsewhere (not JSON, or not a record with an integer
    ``episode_index``, blank lines included) is skipped and numbered (from 1), never
    dropped with what follows it; a repeated index keeps its first record.

    >>> stored_records('{"episode_index": 2}\\n{"episode_index": 2, "x": 1}\\n{"epi')
    ({2: {'episode_index': 2}}, 50, [])
    >>> stored_records('{"episode_index": 0}\\n{"epis\\n\\n[1]\\n{"episode_index": 4}\\n')[::2]
    ({0: {'episode_index': 0}, 4: {'episode_index': 4}}, [2, 3, 4])
    """
    records, kept, bad = {}, 0, []
    for number, line in enumerate(text.splitlines(keepends=True), 1):
        if not line.endswith("\n"):
            break  # a torn last line from a killed run
        kept += len(line)
        try:
            rec = json.loads(line)
            index = rec.get("episode_index") if isinstance(rec, dict) else None
        except json.JSONDecodeError:
            index = None
        if isinstance(index, int) and not isinstance(index, bool):
            records.setdefault(index, rec)
        else:
            bad.append(number)
    return records, kept, bad


_HELD: dict[Path, int] = {}  # run directories this process holds the lock of: their fd


def hold_directory(directory: Path) -> None:
    """Take ``directory``'s write lock for this process (kept until it ends); raise a
    ValueError if another live process holds it."""
    key = directory.resolve()
    if key in _HELD:
        return
    fd = os.open(key / "lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise ValueError(f"out_dir: {directory} is being written by another running process;"
                         " wait for it to end or use another out_dir") from None
    _HELD[key] = fd


class ResultsStore:
    """Append-only per-episode records of one evaluation run; see the module doc.

    Args:
        directory: the run directory (created if missing).
        config: the run's configuration (JSON-serialisable); written on the first open,
            and it must equal the stored one on a later open.

    Examples:
        >>> import tempfile
        >>> d = tempfile.mkdtemp()
        >>> store = ResultsStore(d, {"policy": "frontier"})
        >>> store.append({"episode_index": 3, "success": 1.0})
        >>> sorted(ResultsStore(d, {"policy": "frontier"}).done)
        [3]
        >>> ResultsStore(d, {"policy": "random"})  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: resume: ... (policy: 'frontier' in the stored run, 'random' now); use ...
    """

    def __init__(self, directory: str | Path, config: dict):
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)
        hold_directory(self.dir)
        cfg_path = self.dir / "config.json"
        if cfg_path.exists():
            stored = json.loads(cfg_path.read_text())
            version = config.get("benchmark_version")
            if version is not None and stored.get("benchmark_version") != version:
                raise ValueError(
                    f"resume: {self.dir} holds results of benchmark version "
                    f"{stored.get('benchmark_version', 1)}; this torchnav runs benchmark "
                    f"version {version} (other houses and episodes), so they cannot be "
                    "mixed: use another out_dir or remove it")
            diff = config_diff(stored, config)
            if diff:
                raise ValueError(f"resume: {self.dir} holds a run with another config ("
                                 + "; ".join(diff) + "); use another out_dir")
        else:
            tmp = cfg_path.with_suffix(".tmp")
            tmp.write_text(json.dumps(config, indent=1, sort_keys=True))
            os.replace(tmp, cfg_path)
        self.path = self.dir / "episodes.jsonl"
        self.records: dict[int, dict] = {}
        if self.path.exists():
            text = self.path.read_text()
            self.records, kept, bad = stored_records(text)
            if bad:
                warnings.warn(f"{self.path}: lines {bad} are not episode records; skipped "
                              "(the file keeps them, and every other record)", stacklevel=2)
            if kept != len(text):  # only a torn last line is cut
                self.path.write_text(text[:kept])

    @property
    def done(self) -> set[int]:
        """Episode indices already recorded."""
        return set(self.records)

    def append(self, record: dict) -> None:
        """Write one episode's record (ignored if its index is already recorded)."""
        index = int(record["episode_index"])
        if index in self.records:
            return
        with open(self.path, "a") as f:
            f.write(json.dumps(record) + "\n")
            f.flush()
            os.fsync(f.fileno())
        self.records[index] = record
