"""Failure analysis of a table: each row's outcome counts, and how episodes flow from the
reference row's outcome to another row's (a Sankey diagram: plotly HTML, matplotlib PNG).

Outcomes are the ``failure`` field of the episode records (:mod:`torchnav.eval.failures`).
Flows pair the two rows' first runs episode by episode, so they sum to the episodes both
hold.

>>> a = [{"episode_index": 0, "failure": "success"}, {"episode_index": 1, "failure": "stuck"}]
>>> b = [{"episode_index": 0, "failure": "wrong_object"}, {"episode_index": 1, "failure": "stuck"}]
>>> outcome_flows(a, b)
{('success', 'wrong_object'): 1, ('stuck', 'stuck'): 1}
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from torchnav.eval.failures import FAILURE_MODES


def outcome_flows(ref: list[dict], other: list[dict]) -> dict[tuple[str, str], int]:
    """Return {(reference outcome, other outcome): episodes} over their shared episodes."""
    a = {r["episode_index"]: r["failure"] for r in ref}
    b = {r["episode_index"]: r["failure"] for r in other}
    return dict(Counter((a[i], b[i]) for i in sorted(set(a) & set(b))))


def _nodes(flows: dict[tuple[str, str], int]) -> tuple[list[str], list[str]]:
    left = [m for m in FAILURE_MODES if any(k[0] == m for k in flows)]
    right = [m for m in FAILURE_MODES if any(k[1] == m for k in flows)]
    return left, right


def sankey_html(flows: dict[tuple[str, str], int], names: tuple[str, str], path: Path) -> Path:
    """Write an interactive plotly Sankey of ``flows`` to ``path`` (plotly.js from its CDN)."""
    import plotly.graph_objects as go

    left, right = _nodes(flows)
    labels = [f"{names[0]}: {m}" for m in left] + [f"{names[1]}: {m}" for m in right]
    src = [left.index(a) for a, _ in flows]
    dst = [len(left) + right.index(b) for _, b in flows]
    fig = go.Figure(go.Sankey(node={"label": labels, "pad": 12},
                              link={"source": src, "target": dst, "value": list(flows.values())}))
    fig.update_layout(title=f"episode outcomes: {names[0]} -> {names[1]}")
    fig.write_html(path, include_plotlyjs="cdn")
    return path


def sankey_png(flows: dict[tuple[str, str], int], names: tuple[str, str], path: Path) -> Path:
    """Draw the Sankey of ``flows`` with matplotlib (no browser needed) to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    left, right = _nodes(flows)
    total = sum(flows.values())
    gap = 0.02 * total

    def spans(modes, side):
        out, y = {}, 0.0
        for m in modes:
            n = sum(v for k, v in flows.items() if k[side] == m)
            out[m] = [y, y + n]
            y += n + gap
        return out

    ls, rs = spans(left, 0), spans(right, 1)
    lcur = {m: s[0] for m, s in ls.items()}
    rcur = {m: s[0] for m, s in rs.items()}
    colors = dict(zip(FAILURE_MODES, plt.cm.tab10.colors, strict=False))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    t = np.linspace(0, 1, 50)
    ease = 3 * t ** 2 - 2 * t ** 3
    order = sorted(flows.items(), key=lambda kv: (left.index(kv[0][0]), right.index(kv[0][1])))
    for (a, b), n in order:
        y0, y1 = lcur[a], rcur[b]
        lcur[a] += n
        rcur[b] += n
        lo = y0 + (y1 - y0) * ease
        ax.fill_between(0.1 + 0.8 * t, lo, lo + n, color=colors[a], alpha=0.45, lw=0)
    for spans_, x, ha in ((ls, 0.0, "right"), (rs, 0.9, "left")):
        for m, (y0, y1) in spans_.items():
            ax.add_patch(plt.Rectangle((x, y0), 0.1, y1 - y0, color=colors[m]))
            ax.text(x - 0.01 if ha == "right" else x + 0.11, (y0 + y1) / 2,
                    f"{m} ({y1 - y0:.0f})", ha=ha, va="center", fontsize=8)
    ax.set_xlim(-0.45, 1.45)
    ax.set_ylim(max(s[1] for s in [*ls.values(), *rs.values()]) + gap, -gap)
    ax.axis("off")
    ax.set_title(f"{names[0]} -> {names[1]} ({total} episodes)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
