"""The seed paper's printed figures (``conf/study/paper_values.yaml``), by table and row.

SR, SPL, D-SR and D-SPL are in percent as printed, DTS and D-DTS in metres.

>>> paper_value("2", "Compressed Continuous Transformer Type 2", "SPL")
48.2
>>> paper_value("A3", "Nearest", "DTS") is None  # A3 prints no DTS
True
"""

from __future__ import annotations

import functools
from pathlib import Path

from omegaconf import OmegaConf

PAPER_VALUES = Path(__file__).resolve().parents[2] / "conf" / "study" / "paper_values.yaml"


@functools.cache
def paper_values(path: Path = PAPER_VALUES) -> dict[str, dict[str, dict[str, float]]]:
    """Return {table: {row: {metric: value}}} of the transcribed tables."""
    return OmegaConf.to_container(OmegaConf.load(path))


def paper_value(table: str | None, row: str | None, metric: str) -> float | None:
    """Return the paper's figure of ``metric`` in a row of a table, or None if not printed;
    a row named but not in the table is refused."""
    if table is None or row is None:
        return None
    rows = paper_values().get(str(table))
    if rows is None or row not in rows:
        raise ValueError(f"paper row {row!r} of table {table!r} is not in {PAPER_VALUES}; "
                         f"rows: {sorted(rows or {})}")
    return rows[row].get(metric)
