"""What matters, in one picture: per design axis (table), each row's paired SR and SPL
difference to its reference row with its 95 % interval (resampling houses where known)."""

from __future__ import annotations

from pathlib import Path


def forest_entries(table_rows: list[dict]) -> list[tuple[str, str, dict]]:
    """Return (axis, label, {"SR": diff, "SPL": diff}) of the rows that have a difference
    to their reference (``vs_ref_SR`` of :func:`~torchnav.study.table_writer.table_rows`
    over at least one shared episode)."""
    return [(r["table"], f"{r['label']} - {r['reference']}",
             {"SR": r["vs_ref_SR"], "SPL": r["vs_ref_SPL"]})
            for r in table_rows if r.get("vs_ref_SR", {}).get("episodes")]


def forest_plot(entries: list[tuple[str, str, dict]], path: Path) -> Path | None:
    """Draw the forest plot of ``entries`` to ``path``; None (nothing drawn) without any."""
    if not entries:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 0.35 * len(entries) + 1.2), sharey=True)
    ys = list(range(len(entries)))[::-1]
    colors = {}
    for ax, metric in zip(axes, ("SR", "SPL"), strict=True):
        for y, (axis, _, d) in zip(ys, entries, strict=True):
            m = d[metric]
            half = m["ci_house"] if m.get("ci_house") is not None else m["ci"]
            c = colors.setdefault(axis, plt.cm.tab10.colors[len(colors) % 10])
            ax.errorbar(100 * m["mean"], y, xerr=100 * half, fmt="o", color=c, capsize=3)
        ax.axvline(0, color="0.5", lw=0.8)
        ax.set_xlabel(f"Δ{metric} vs reference row (points, 95 %)")
    axes[0].set_yticks(ys, [f"{a}: {lab}" for a, lab, _ in entries], fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
