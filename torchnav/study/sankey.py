"""A Sankey diagram of episodes flowing through stages (columns of named nodes), written
as an interactive plotly HTML and drawn with matplotlib as a PNG (no browser needed).

A link ``(c, a, b) -> n`` carries ``n`` episodes from node ``a`` of column ``c`` to node
``b`` of column ``c + 1``; a column's nodes are listed in the order they are drawn.

>>> s = Sankey((("seen", "never seen"), ("reached", "not reached")),
...            {(0, "seen", "reached"): 2, (0, "never seen", "not reached"): 1},
...            ("goal seen?", "reached?"), "a row")
>>> s.node_totals(1)
{'reached': 2, 'not reached': 1}
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Sankey:
    """Columns of node names, the links between neighbouring columns, a title per column
    and the figure's title."""

    stages: tuple[tuple[str, ...], ...]
    links: dict[tuple[int, str, str], int]
    column_titles: tuple[str, ...]
    title: str

    def __post_init__(self):
        if len(self.column_titles) != len(self.stages):
            raise ValueError(f"column_titles: {len(self.column_titles)} titles for "
                             f"{len(self.stages)} stages")
        for c, a, b in self.links:
            if not (0 <= c < len(self.stages) - 1 and a in self.stages[c]
                    and b in self.stages[c + 1]):
                raise ValueError(f"links: ({c}, {a!r}, {b!r}) joins no node of column {c} "
                                 f"to one of column {c + 1}; allowed columns 0.."
                                 f"{len(self.stages) - 2}, nodes {self.stages}")

    def node_totals(self, column: int) -> dict[str, int]:
        """Return the episodes through each node of ``column`` that carries any."""
        side, c = (1, column - 1) if column else (0, 0)
        out = {}
        for k, n in self.links.items():
            if k[0] == c:
                out[k[1 + side]] = out.get(k[1 + side], 0) + n
        return {m: out[m] for m in self.stages[column] if out.get(m)}


def sankey_html(sankey: Sankey, path: Path) -> Path:
    """Write an interactive plotly Sankey to ``path`` (plotly.js from its CDN)."""
    import plotly.graph_objects as go

    index, labels = {}, []
    for c in range(len(sankey.stages)):
        for m in sankey.node_totals(c):
            index[c, m] = len(labels)
            labels.append(f"{sankey.column_titles[c]} {m}")
    keys = list(sankey.links)
    fig = go.Figure(go.Sankey(
        node={"label": labels, "pad": 12},
        link={"source": [index[c, a] for c, a, _ in keys],
              "target": [index[c + 1, b] for c, _, b in keys],
              "value": [sankey.links[k] for k in keys]}))
    fig.update_layout(title=sankey.title)
    fig.write_html(path, include_plotlyjs="cdn")
    return path


def sankey_png(sankey: Sankey, path: Path) -> Path:
    """Draw the Sankey with matplotlib to ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    ncol = len(sankey.stages)
    totals = [sankey.node_totals(c) for c in range(ncol)]
    total = sum(totals[0].values())
    gap = 0.02 * total
    spans = []
    for t in totals:
        out, y = {}, 0.0
        for m, n in t.items():
            out[m] = [y, y + n]
            y += n + gap
        spans.append(out)
    names = list(dict.fromkeys(m for stage in sankey.stages for m in stage))
    colors = {m: plt.cm.tab10.colors[i % 10] for i, m in enumerate(names)}
    width, step = 0.1, 1.0
    fig, ax = plt.subplots(figsize=(3.5 + 2.5 * ncol, 4.5))
    t = np.linspace(0, 1, 50)
    ease = 3 * t ** 2 - 2 * t ** 3
    for c in range(ncol - 1):
        out_cur = {m: s[0] for m, s in spans[c].items()}
        in_cur = {m: s[0] for m, s in spans[c + 1].items()}
        order = sorted(((k, n) for k, n in sankey.links.items() if k[0] == c and n),
                       key=lambda kn: (sankey.stages[c].index(kn[0][1]),
                                       sankey.stages[c + 1].index(kn[0][2])))
        for (_, a, b), n in order:
            y0, y1 = out_cur[a], in_cur[b]
            out_cur[a] += n
            in_cur[b] += n
            lo = y0 + (y1 - y0) * ease
            ax.fill_between(c * step + width + (step - width) * t, lo, lo + n,
                            color=colors[a], alpha=0.45, lw=0)
    for c, col in enumerate(spans):
        x = c * step
        last = c == ncol - 1
        for m, (y0, y1) in col.items():
            ax.add_patch(plt.Rectangle((x, y0), width, y1 - y0, color=colors[m]))
            ax.text(x + width + 0.01 if last else x - 0.01, (y0 + y1) / 2,
                    f"{m} ({y1 - y0:.0f})", ha="left" if last else "right", va="center",
                    fontsize=8, bbox={"fc": "white", "ec": "none", "alpha": 0.7, "pad": 1}
                    if 0 < c < ncol - 1 else None)
        ax.text(x + width / 2, -gap, sankey.column_titles[c], ha="center", va="bottom",
                fontsize=8, weight="bold")
    ax.set_xlim(-0.75, (ncol - 1) * step + width + 0.75)
    top = max(s[1] for col in spans for s in col.values())
    ax.set_ylim(top + gap, -4 * gap)
    ax.axis("off")
    ax.set_title(f"{sankey.title} ({total} episodes)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
