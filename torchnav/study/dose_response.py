"""A dose-response figure: SR and SPL of a table's rows against the ``dose`` they carry.

A row with ``dose: [curve, x]`` (:mod:`torchnav.study.tables`) is the point at ``x`` of
``curve``; the table's ``dose_axis`` names what ``x`` measures (the perception table's
noisy-detector rows: the instance miss rate, the other error rates at their defaults).
Each point carries its 95 % half-width (the wider of over-episodes and resampling houses);
each reference row of a curve's points (ground truth: no error model at all, so no point
on the axis) is drawn once, as a dashed line.

>>> rows = [{"row": "r", "label": "R", "SR": 0.9, "episodes": 4},
...         {"row": "a", "label": "A", "SR": 0.5, "episodes": 4, "reference": "r"},
...         {"row": "b", "label": "B", "SR": 0.8, "episodes": 4, "reference": "r"}]
>>> doses = {"a": ("C", 0.4), "b": ("C", 0.1)}
>>> [(x, r["row"]) for x, r in dose_curves(rows, doses)["C"]]  # sorted by dose
[(0.1, 'b'), (0.4, 'a')]
"""

from __future__ import annotations

from pathlib import Path

from torchnav.study.tables import Table

METRICS = ("SR", "SPL")


def dose_curves(entries: list[dict], doses: dict[str, tuple[str, float]]
                ) -> dict[str, list[tuple[float, dict]]]:
    """Return, per curve, its rows with results (of ``entries``, the table writer's row
    dicts) as (dose, row dict), sorted by dose."""
    curves: dict[str, list[tuple[float, dict]]] = {}
    for r in entries:
        if r["row"] in doses and "episodes" in r:
            curve, x = doses[r["row"]]
            curves.setdefault(curve, []).append((x, r))
    return {c: sorted(points, key=lambda p: p[0]) for c, points in curves.items()}


def _half(r: dict, metric: str) -> float:
    return max(r.get(f"{metric}_ci") or 0.0, r.get(f"{metric}_ci_house") or 0.0)


def dose_plot(table: Table, entries: list[dict], path: Path) -> Path | None:
    """Draw ``table``'s dose-response figure from ``entries`` (the table writer's row
    dicts) to ``path``; None, and no file left at ``path``, where no row with a dose has
    results."""
    doses = {n: row.dose for n, row in table.rows.items() if row.dose is not None}
    curves = dose_curves(entries, doses)
    if not curves:
        path.unlink(missing_ok=True)  # a figure of earlier results would be shown as current
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_name = {r["row"]: r for r in entries}
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for ax, metric in zip(axes, METRICS, strict=True):
        drawn = set()
        for i, (curve, points) in enumerate(curves.items()):
            color = plt.cm.tab10.colors[i % 10]
            xs = [x for x, _ in points]
            ax.errorbar(xs, [100 * r[metric] for _, r in points],
                        yerr=[100 * _half(r, metric) for _, r in points], fmt="o-",
                        color=color, capsize=3,
                        label=f"{curve} ({min(r['episodes'] for _, r in points)}+ episodes)")
            refs = dict.fromkeys(r.get("reference") for _, r in points)
            for name in (n for n in refs if n not in drawn):
                ref = by_name.get(name, {})
                if "episodes" in ref:  # a reference without results: no line
                    ax.axhline(100 * ref[metric], color=color, ls="--", lw=1,
                               label=f"{ref['label']} (no error model)")
                drawn.add(name)
        ax.set_xlabel(table.dose_axis)
        ax.set_ylabel(f"{metric} (%, 95 %)")
        ax.set_ylim(0, 100)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Dose-response: {table.title}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
