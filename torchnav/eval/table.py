"""Metric tables as markdown (the study's column order).

A cell is the mean ± the 95 % half-width over episodes, then, where the summary holds
one, ``(h ± ...)``: the half-width of the interval that resamples houses
(:mod:`torchnav.eval.house_bootstrap`).

>>> print(markdown_table([{"name": "x", "SR": 0.5, "SR_ci": 0.1, "SR_ci_house": 0.3,
...                        "episodes": 2}]))
| run | episodes | SR | SPL | DTS | D-SR | D-SPL | D-DTS |
|---|---|---|---|---|---|---|---|
| x | 2 | 0.500 ± 0.100 (h ± 0.300) | - | - | - | - | - |
"""

from __future__ import annotations

COLUMNS = ("SR", "SPL", "DTS", "D-SR", "D-SPL", "D-DTS")


def markdown_table(rows: list[dict]) -> str:
    """Return a markdown table of summaries (value ± 95% CI half-width) per named run."""
    head = "| run | episodes | " + " | ".join(COLUMNS) + " |"
    lines = [head, "|" + "---|" * (len(COLUMNS) + 2)]
    for r in rows:
        cells = []
        for c in COLUMNS:
            if c in r:
                ci, house = r.get(f"{c}_ci"), r.get(f"{c}_ci_house")
                cells.append(f"{r[c]:.3f}" + (f" ± {ci:.3f}" if ci is not None else "")
                             + (f" (h ± {house:.3f})" if house is not None else ""))
            else:
                cells.append("-")
        lines.append(f"| {r.get('name', '')} | {r.get('episodes', '')} | " + " | ".join(cells)
                     + " |")
    return "\n".join(lines)
