"""A dose-response figure: SR and SPL of a table's rows against the ``dose`` they carry.

A row with ``dose: [axis, curve, x]`` (:mod:`torchnav.study.tables`; or several such
points) is the point at ``x`` of ``curve`` on ``axis``, one of the table's ``dose_axes``
(axis name -> what ``x`` measures; the perception table's noisy-detector rows: the
instance miss rate, the rate at which a non-goal object is called a goal, and the
per-frame rate of false-goal blobs, each with the other error rates at their defaults).
The figure holds one line of panels (SR, SPL) per axis. Each point carries its 95 %
half-width (the wider of over-episodes and resampling houses); each reference row of a
curve's points (ground truth: no error model at all, so no point on the axis) is drawn
once per panel, as a dashed line.

>>> rows = [{"row": "r", "label": "R", "SR": 0.9, "episodes": 4},
...         {"row": "a", "label": "A", "SR": 0.5, "episodes": 4, "reference": "r"},
...         {"row": "b", "label": "B", "SR": 0.8, "episodes": 4, "reference": "r"},
...         {"row": "c", "label": "C", "SR": 0.7, "episodes": 4, "reference": "r"}]
>>> doses = {"a": [("miss", "C", 0.4)], "b": [("miss", "C", 0.1), ("fp", "C", 0.0)],
...          "c": [("fp", "C", 0.2)]}
>>> curves = dose_curves(rows, doses)
>>> [(x, r["row"]) for x, r in curves["miss"]["C"]], list(curves)  # sorted by dose
([(0.1, 'b'), (0.4, 'a')], ['miss', 'fp'])
>>> [(x, r["row"]) for x, r in curves["fp"]["C"]]  # b is a point on both axes
[(0.0, 'b'), (0.2, 'c')]
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path

from torchnav.study.tables import Table

METRICS = ("SR", "SPL")


def dose_curves(entries: list[dict], doses: dict[str, Sequence[tuple[str, str, float]]]
                ) -> dict[str, dict[str, list[tuple[float, dict]]]]:
    """Return, per axis and curve, its rows with results (of ``entries``, the table
    writer's row dicts; ``doses``: row name -> its (axis, curve, x) points) as (dose, row
    dict), sorted by dose."""
    axes: dict[str, dict[str, list[tuple[float, dict]]]] = {}
    for r in (r for r in entries if "episodes" in r):
        for axis, curve, x in doses.get(r["row"], ()):
            axes.setdefault(axis, {}).setdefault(curve, []).append((x, r))
    return {a: {c: sorted(p, key=lambda q: q[0]) for c, p in curves.items()}
            for a, curves in axes.items()}


def _half(r: dict, metric: str) -> float:
    return max(r.get(f"{metric}_ci") or 0.0, r.get(f"{metric}_ci_house") or 0.0)


def _panel(ax, curves: dict[str, list[tuple[float, dict]]], metric: str,
           by_name: dict[str, dict], colors) -> None:
    drawn = set()
    for i, (curve, points) in enumerate(curves.items()):
        color = colors[i % len(colors)]
        ax.errorbar([x for x, _ in points], [100 * r[metric] for _, r in points],
                    yerr=[100 * _half(r, metric) for _, r in points], fmt="o-",
                    color=color, capsize=3,
                    label=f"{curve} ({min(r['episodes'] for _, r in points)}+ episodes)")
        for name in (n for n in dict.fromkeys(r.get("reference") for _, r in points)
                     if n not in drawn):
            ref = by_name.get(name, {})
            if "episodes" in ref:  # a reference without results: no line
                ax.axhline(100 * ref[metric], color=color, ls="--", lw=1,
                           label=f"{ref['label']} (no error model)")
            drawn.add(name)
    ax.set_ylabel(f"{metric} (%, 95 %)")
    ax.set_ylim(0, 100)


def dose_plot(table: Table, entries: list[dict], path: Path) -> Path | None:
    """Draw ``table``'s dose-response figure from ``entries`` (the table writer's row
    dicts) to ``path``; None, and no file left at ``path``, where no row with a dose has
    results."""
    doses = {n: row.dose for n, row in table.rows.items()}
    axes_curves = dose_curves(entries, doses)
    if not axes_curves:
        path.unlink(missing_ok=True)  # a figure of earlier results would be shown as current
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_name = {r["row"]: r for r in entries}
    fig, grid = plt.subplots(len(axes_curves), 2, figsize=(10, 3.8 * len(axes_curves)),
                             squeeze=False)
    for panels, (axis, curves) in zip(grid, axes_curves.items(), strict=True):
        for ax, metric in zip(panels, METRICS, strict=True):
            _panel(ax, curves, metric, by_name, plt.cm.tab10.colors)
            ax.set_xlabel(textwrap.fill(table.dose_axes[axis], 60), fontsize=8)
        panels[0].legend(fontsize=7)
    fig.suptitle(f"Dose-response: {table.title}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
