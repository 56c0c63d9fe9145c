"""``input_file_digests``: what the files an evaluation reads hold, for its run identity.

A run's config names its checkpoints and episode files by path; the same path can later
hold another file (a detector retrained, a policy trained again). The run config that
``ResultsStore`` compares on resume therefore carries each such file's SHA-256, so a
resumed run whose checkpoint changed is refused instead of mixing two models' episodes.

>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "net.pt"
>>> _ = p.write_bytes(b"weights")
>>> input_file_digests({"detector": {"options": {"checkpoint": str(p)}}, "policy": {}})
{'detector.options.checkpoint': '9a129038d9a00aed0cf6a7ea059ca50a813449061ab87848cf1a13eafdf33b2c'}
"""

from __future__ import annotations

import hashlib
from pathlib import Path

FILE_FIELDS = ("detector.options.checkpoint", "policy.checkpoint", "eval.split")


def file_digest(path: Path) -> str:
    """Return the SHA-256 hex digest of the file at ``path``."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def input_file_digests(config: dict) -> dict[str, str]:
    """Return ``{field: sha256}`` for each field of ``FILE_FIELDS`` in ``config`` (a plain
    nested dict) that names an existing file; a split name such as ``val`` names none."""
    digests = {}
    for field in FILE_FIELDS:
        value = config
        for part in field.split("."):
            value = value.get(part) if isinstance(value, dict) else None
        if isinstance(value, str) and value and Path(value).is_file():
            digests[field] = file_digest(Path(value))
    return digests
