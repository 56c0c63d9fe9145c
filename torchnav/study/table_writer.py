"""A study table as the paper prints it, from its rows' results: markdown, CSV and JSON.

Per row: SR, SPL, DTS, D-SR, D-SPL, D-DTS with their 95 % half-widths over episodes and
resampling houses and the paper's figure beside each; the paired difference in SR and
SPL to the row's reference row over their shared episodes, with its sign test; and, for
an RL row, its learning check (trained minus untrained start, paired, SR). SR, SPL,
D-SR and D-SPL are printed in percent like the paper, DTS and D-DTS in metres.

>>> cell(0.5, 0.25, None, 83.8, percent=True)
'50.0 ±25.0 [83.8]'
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path

from torchnav.eval.metrics import METRIC_NAMES
from torchnav.perception.detector_quality import quality_line, read_quality
from torchnav.study.paper_values import paper_value
from torchnav.study.row_results import (
    FRACTIONS,
    METRIC_KEYS,
    RowData,
    contrast,
    rule_of_three,
)
from torchnav.study.tables import Table

COLUMNS = tuple(METRIC_NAMES.values())  # SR, SPL, DTS, D-SR, D-SPL, D-DTS


def cell(value: float, ci: float | None, ci_house: float | None, paper: float | None,
         percent: bool) -> str:
    """Return ``value ±ci/ci_house [paper]`` (percent for a rate)."""
    s = 100.0 if percent else 1.0
    digits = 1 if percent else 3
    out = f"{value * s:.{digits}f}"
    if ci is not None:
        out += f" ±{ci * s:.{digits}f}"
        if ci_house is not None:
            out += f"/{ci_house * s:.{digits}f}"
    return out + (f" [{paper:.{digits}f}]" if paper is not None else "")


def floored(half_width: float | None, episodes: int) -> float | None:
    """Return a fraction's 95 % half-width over ``episodes``, at least the rule of three's
    (a row's or a difference's: within +-1 per episode).

    >>> floored(0.0, 50), floored(0.2, 50), floored(None, 50)  # 50 of 50 succeed: not +-0
    (0.06, 0.2, None)
    """
    return None if half_width is None else max(half_width, rule_of_three(1, episodes))


def _paired(terms, metric: str) -> dict:
    try:
        d = contrast(terms, METRIC_KEYS[metric])
    except ValueError:  # rows of different splits or disjoint capped runs
        return {"episodes": 0}
    n = d["episodes"]
    ci, house = d["ci"], d.get("ci_house")
    if metric in FRACTIONS:
        ci, house = floored(ci, n), floored(house, n)
    return {"mean": d["mean"], "ci": ci, "ci_house": house, "ci_floor": rule_of_three(1, n),
            "p": d["p"], "won": d["won"], "lost": d["lost"], "episodes": n}


def detector_options(overrides: Sequence[str]) -> dict[str, str]:
    """Return the ``detector.options.<name>=<value>`` overrides of a row's eval (with or
    without hydra's leading ``+``) as a dict.

    >>> detector_options(["policy=corner", "detector.options.checkpoint=outputs/a.pt",
    ...                   "+detector.options.score_threshold=0.5"])
    {'checkpoint': 'outputs/a.pt', 'score_threshold': '0.5'}
    """
    key = "detector.options."
    return dict(o.lstrip("+")[len(key):].split("=", 1) for o in overrides
                if o.lstrip("+").startswith(key))


def table_rows(table: Table, rows: dict[str, RowData], init: dict[str, RowData],
               states: dict[str, str]) -> list[dict]:
    """Return one dict per row of ``table`` (its figures where it has results)."""
    out = []
    for row in table.rows.values():
        r = {"table": table.name, "row": row.name, "label": row.label, "paper_row": row.paper,
             "state": states.get(row.name, ""), "reference": table.reference_of(row)}
        for c in COLUMNS:
            r[f"paper_{c}"] = paper_value(table.paper_table, row.paper, c)
        options = detector_options(row.eval)
        checkpoint = options.pop("checkpoint", None)
        if checkpoint is not None:
            quality = read_quality(checkpoint)
            r["detector_checkpoint"] = checkpoint
            r["detector_options"] = [f"{k}={v}" for k, v in options.items()]
            r["detector_quality"] = (f"{quality['title']}: {quality_line(quality)}" if quality
                                     else "not measured (python recipes/detector_quality.py "
                                     f"--checkpoint {checkpoint} --backend ...)")
        data = rows.get(row.name)
        if data is not None:
            r["episodes"] = len(data.episodes)
            r.update(data.summary())
            r["ci_floor"] = rule_of_three(1, r["episodes"])  # of the percent cells
            for c in FRACTIONS:
                for k in (f"{c}_ci", f"{c}_ci_house"):
                    if k in r:
                        r[k] = floored(r[k], r["episodes"])
            ref = rows.get(r["reference"])
            if ref is not None and row.name != r["reference"]:
                for c in ("SR", "SPL"):
                    r[f"vs_ref_{c}"] = _paired([(1.0, data), (-1.0, ref)], c)
            if row.name in init:
                r["learning_SR"] = _paired([(1.0, data), (-1.0, init[row.name])], "SR")
        out.append(r)
    return out


def diff_cell(d: dict | None, episodes: int | None = None) -> str:
    """Return a paired difference (percent points) as ``mean ±ci/ci_house (p ...)``, with
    its episode count where it differs from the row's ``episodes``.

    >>> diff_cell({"mean": 0.1, "ci": 0.05, "p": 0.02, "episodes": 40}, episodes=50)
    '+10.0 ±5.0 (p 0.02, 40 episodes)'
    >>> diff_cell({"episodes": 0})  # the two rows hold no episode in common
    'no shared episode'
    """
    if not d:
        return "-"
    if d.get("episodes") == 0:
        return "no shared episode"
    house = f"/{100 * d['ci_house']:.1f}" if d.get("ci_house") is not None else ""
    p = "n/a" if d["p"] is None else d["p"]  # None: rows of unequal run counts
    n = f", {d['episodes']} episodes" if episodes is not None and d["episodes"] != episodes \
        else ""
    return f"{100 * d['mean']:+.1f} ±{100 * d['ci']:.1f}{house} (p {p}{n})"


def markdown_grid(head: list[str], body: list[list[str]]) -> list[str]:
    """Return the lines of a markdown table: its head, the rule, one line per body row.

    >>> markdown_grid(["row", "SR"], [["a", "0.5"]])
    ['| row | SR |', '|---|---|', '| a | 0.5 |']
    """
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
            *("| " + " | ".join(cells) + " |" for cells in body)]


def table_markdown(table: Table, rows: list[dict], rule: str) -> str:
    """Return the markdown of a table's rows (from :func:`table_rows`)."""
    head = ["row", "state", "episodes", *COLUMNS, "ΔSR vs ref", "ΔSPL vs ref", "learned ΔSR"]
    lines = [f"### {table.title}", "",
             f"{rule}. Cells: ours ±95 % half-width over episodes/resampling houses "
             "[the paper's figure, on Gibson: not this benchmark]; SR, SPL, D-SR, D-SPL in "
             "%, DTS, D-DTS in m; a percent half-width is at least the rule of three's 3/n "
             "(n episodes). Δ: paired difference over shared episodes, sign-test p; "
             "learned ΔSR: trained minus its untrained start. An RL row pools its seeds per "
             "episode; its episodes are those every seed holds. "
             f"Reference: `{table.reference}`.", ""]
    body = []
    for r in rows:
        cells = [r["label"], r["state"], str(r.get("episodes", 0))]
        for c in COLUMNS:
            if c in r:
                cells.append(cell(r[c], r.get(f"{c}_ci"), r.get(f"{c}_ci_house"),
                                  r[f"paper_{c}"], c in FRACTIONS))
            else:
                p = r[f"paper_{c}"]
                cells.append("-" + (f" [{p:.{1 if c in FRACTIONS else 3}f}]" if p is not None
                                    else ""))
        n = r.get("episodes")
        cells += [diff_cell(r.get(k), n) for k in ("vs_ref_SR", "vs_ref_SPL", "learning_SR")]
        body.append(cells)
    lines += markdown_grid(head, body)
    rated = {r["detector_checkpoint"]: r["detector_quality"] for r in rows
             if "detector_checkpoint" in r}
    if rated:
        lines += ["", "Detector quality on held-out val-house frames (`<checkpoint>.quality.json`"
                  ", written by the training recipe or `recipes/detector_quality.py`):", ""]
        for checkpoint, quality in rated.items():
            users = ", ".join(r["label"] + (f" [with {', '.join(r['detector_options'])}: not the "
                                            "measured setting]" if r["detector_options"] else "")
                              for r in rows if r.get("detector_checkpoint") == checkpoint)
            lines.append(f"- `{checkpoint}` ({users}): {quality}")
    return "\n".join(lines)


def flat(r: dict) -> dict:
    """Return a row dict with nested paired results flattened (``vs_ref_SR_mean`` ...)."""
    out = {}
    for k, v in r.items():
        if isinstance(v, dict):
            out.update({f"{k}_{kk}": vv for kk, vv in v.items()})
        else:
            out[k] = v
    return out


def write_table(table: Table, rows: list[dict], rule: str, out_dir: Path) -> str:
    """Write ``table.md``, ``table.csv`` and ``table.json`` into ``out_dir``; return the
    markdown."""
    out_dir.mkdir(parents=True, exist_ok=True)
    md = table_markdown(table, rows, rule)
    (out_dir / "table.md").write_text(md + "\n")
    (out_dir / "table.json").write_text(json.dumps({"table": table.name, "title": table.title,
                                                    "rule": rule, "rows": rows}, indent=1))
    flats = [flat(r) for r in rows]
    names = list(dict.fromkeys(k for f in flats for k in f))
    with open(out_dir / "table.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=names)
        w.writeheader()
        w.writerows(flats)
    return md
