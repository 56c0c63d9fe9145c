"""Benchmark reports: a titled markdown table, printed and written to results/.

>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "x.txt"
>>> print(write_report(p, "demo", ["B", "fps"], [[1, "10"]]))
# demo
<BLANKLINE>
| B | fps |
|---|---|
| 1 | 10 |
<BLANKLINE>
"""

from __future__ import annotations

import platform
import time
from pathlib import Path

import torch


def machine() -> str:
    """Return the date, CPU, thread count and torch build, for a report title."""
    return (f"{time.strftime('%Y-%m-%d')}, {platform.processor() or platform.machine()}, "
            f"{torch.get_num_threads()} threads, torch {torch.__version__}")


def report_text(title: str, header: list[str], rows: list[list]) -> str:
    """Return ``# title`` and a markdown table of ``rows``.

    >>> report_text("t", ["a", "b"], [[1, 2]]).splitlines()[2:]
    ['| a | b |', '|---|---|', '| 1 | 2 |']
    """
    lines = [f"# {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_report(path: Path, title: str, header: list[str], rows: list[list]) -> str:
    """Write :func:`report_text` to ``path``; return the text."""
    text = report_text(title, header, rows)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return text
