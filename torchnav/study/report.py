"""Write a study's tables, failure analysis, forest plots and judged findings from what
its run folders hold (rows without results show as such; nothing is recomputed).

Per table, under its folder (:func:`~torchnav.study.plan.table_dir`): ``table.{md,csv,json}``,
``failures.{md,json}`` (outcome and funnel counts per row), ``sankey_<row>.{html,png}``
(reference row -> row), ``funnel_<row>.{html,png}`` (goal seen? -> reached? -> stopped
right?), ``forest.png`` and, where its rows carry a dose, ``dose_response.png``; under
the study's root: ``findings.{md,json}`` and ``forest.png`` (every table).
``results.md`` gathers them (``docs/results.md`` for the tables' own splits).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from torchnav.study.dose_response import dose_plot
from torchnav.study.findings import findings_markdown, judge_findings, load_findings
from torchnav.study.forest_plot import forest_entries, forest_plot
from torchnav.study.nested_compose import nested_config
from torchnav.study.outcome_flows import (
    FUNNEL_STAGES,
    NEAR_GOAL_DISTANCE,
    OUTCOMES,
    funnel_paths,
    funnel_sankey,
    new_and_gone,
    outcome_counts,
    outcome_flows,
    outcome_sankey,
)
from torchnav.study.plan import (
    StudySettings,
    eval_split_overrides,
    run_dirs,
    split_of,
    study_root,
    table_dir,
)
from torchnav.study.readme_block import replace_block, study_block
from torchnav.study.row_results import RowData, load_row
from torchnav.study.sankey import sankey_html, sankey_png
from torchnav.study.status import row_status, wanted_episodes
from torchnav.study.table_writer import markdown_grid, table_rows, write_table
from torchnav.study.tables import Table


def table_data(settings: StudySettings, table: Table) -> tuple[dict[str, RowData],
                                                                dict[str, RowData]]:
    """Return a table's rows with results: ({row: trained / heuristic}, {row: untrained})."""
    wanted = wanted_episodes(split_of(settings, table), settings.episodes)
    rows, init = {}, {}
    for row in table.rows.values():
        data = load_row(run_dirs(settings, table, row), wanted)
        if data is not None:
            rows[row.name] = data
        if row.is_rl:
            start = load_row(run_dirs(settings, table, row, init=True), wanted)
            if start is not None:
                init[row.name] = start
    return rows, init


def rule_of(settings: StudySettings, table: Table) -> str:
    """Return the success and SPL rules the table's stored runs were evaluated under."""
    rules = set()
    for row in table.rows.values():
        for d in run_dirs(settings, table, row):
            if (d / "config.json").exists():
                e = json.loads((d / "config.json").read_text())["eval"]
                rules.add(f"eval.success_rule={e['success_rule']}, "
                          f"eval.spl_distance={e['spl_distance']}")
    split = split_of(settings, table)
    if not rules:  # none run yet: the rules its runs will use
        e = nested_config("evaluate", [*eval_split_overrides(split, None),
                                       *settings.eval_overrides]).eval
        rules.add(f"eval.success_rule={e.success_rule}, eval.spl_distance={e.spl_distance} "
                  "(no runs yet)")
    return f"Split `{split}`; " + "; ".join(sorted(rules))


FUNNEL_NOTE = ("its records predate `goal_seen` / `reached`; re-run its evaluation for the "
               "funnel")


def _share(n: int, total: int) -> str:
    return f"{n} ({100 * n / total:.0f} %)"


def reference_flows(table: Table, rows: dict[str, RowData]
                    ) -> dict[str, tuple[str, dict[tuple[str, str], int]]]:
    """Return {row: (its reference row, :func:`outcome_flows` of their first runs)} for the
    rows whose reference row has results on an episode they share."""
    out = {}
    for name, data in rows.items():
        ref = table.reference_of(table.rows[name])
        if name != ref and ref in rows:
            flows = outcome_flows(rows[ref].runs[0], data.runs[0])
            if flows:
                out[name] = ref, flows
    return out


def far_vs_reference(table: Table, rows: dict[str, RowData]) -> dict[str, dict[str, int]]:
    """Return per row of :func:`reference_flows` its far stops beside its reference's:
    ``new`` (the row stopped far from the goal, the reference did not), ``gone`` (the
    reverse) and ``episodes`` (shared)."""
    out = {}
    for name, (_, flows) in reference_flows(table, rows).items():
        new, gone = new_and_gone(flows, "stopped_far_from_goal")
        out[name] = {"new": new, "gone": gone, "episodes": sum(flows.values())}
    return out


def breakdown_markdown(table: Table, rows: dict[str, RowData]) -> str:
    """Return the outcome counts (all seeds) per row with results, and its far stops beside
    its reference row's, as markdown."""
    counts = {n: outcome_counts(d.records) for n, d in rows.items()}
    modes = [m for m in OUTCOMES if any(m in c for c in counts.values())]
    far = far_vs_reference(table, rows)
    lines = [f"#### Failure breakdown: {table.title}", "",
             "Episodes of every seed. `stopped_near_goal` / `stopped_far_from_goal`: stop "
             f"called outside the success region, within / more than {NEAR_GOAL_DISTANCE} m "
             "of it (far: the map held the goal where none is reachable nearby: a false "
             "detection, a goal behind a wall or on another storey). Far vs ref: episodes "
             "(first seed) this row stopped far and its reference did not / the reverse; "
             "against a ground-truth reference, the first are the detections' doing. See "
             "docs/study.md.", ""]
    body = []
    for n, c in counts.items():
        total = sum(c.values())
        f = far.get(n)
        vs = f"+{f['new']} / -{f['gone']} of {f['episodes']}" if f else "-"
        body.append([table.rows[n].label, *(_share(c.get(m, 0), total) for m in modes), vs])
    lines += markdown_grid(["row", *modes, "far vs ref"], body)
    return "\n".join(lines)


def funnel_markdown(table: Table, rows: dict[str, RowData]) -> str:
    """Return the funnel's stage counts (all seeds) per row with results, as markdown (a
    note for a row whose records predate it)."""
    sankeys = {n: funnel_sankey(p, n) for n, d in rows.items()
               if (p := funnel_paths(d.records)) is not None}
    stages = {n: {m: k for c in range(3) for m, k in s.node_totals(c).items()}
              for n, s in sankeys.items()}
    nodes = [m for stage in FUNNEL_STAGES for m in stage
             if m != "no map" or any(s.get(m) for s in stages.values())]
    lines = [f"#### Funnel (goal seen? -> reached? -> stopped right?): {table.title}", "",
             "Each stage sums to the row's episodes (every seed); `reached`: stood in the "
             "success region at some step; the flows are in `failures.json` and "
             "`funnel_<row>.html`.", ""]
    body = []
    for n, d in rows.items():
        s = stages.get(n)
        total = len(d.records)
        body.append([table.rows[n].label, str(total),
                     *([f"n/a: {FUNNEL_NOTE}"] if s is None else
                       (_share(s.get(m, 0), total) for m in nodes))])
    lines += markdown_grid(["row", "episodes", *nodes], body)
    return "\n".join(lines)


def failures_markdown(table: Table, rows: dict[str, RowData]) -> str:
    """Return the failure breakdown and the funnel of a table's rows with results."""
    return breakdown_markdown(table, rows) + "\n\n" + funnel_markdown(table, rows)


def failures_json(table: Table, rows: dict[str, RowData]) -> dict:
    """Return each row's outcome counts, far stops vs its reference and funnel paths (None,
    with a note, for records that predate ``goal_seen`` / ``reached``)."""
    far = far_vs_reference(table, rows)
    out = {}
    for n, d in rows.items():
        paths = funnel_paths(d.records)
        out[n] = {"episodes": len(d.records), "outcomes": outcome_counts(d.records),
                  "far_vs_reference": far.get(n),
                  "funnel": None if paths is None else [
                      {"seen": s, "reached": r, "end": e, "episodes": k}
                      for (s, r, e), k in paths.items()]}
        if paths is None:
            out[n]["funnel_note"] = FUNNEL_NOTE
    return {"near_goal_distance_m": NEAR_GOAL_DISTANCE, "rows": out}


def write_failure_analysis(table: Table, rows: dict[str, RowData], out: Path) -> str:
    """Write ``failures.{md,json}``, ``sankey_<row>.{html,png}`` (reference row -> row) and
    ``funnel_<row>.{html,png}`` into ``out``; return the markdown."""
    fmd = failures_markdown(table, rows)
    (out / "failures.md").write_text(fmd + "\n")
    (out / "failures.json").write_text(json.dumps(failures_json(table, rows), indent=1))
    for name, (ref, flows) in reference_flows(table, rows).items():
        s = outcome_sankey(flows, (ref, name))
        sankey_html(s, out / f"sankey_{name}.html")
        sankey_png(s, out / f"sankey_{name}.png")
    for name, data in rows.items():
        paths = funnel_paths(data.records)
        if paths is not None:
            s = funnel_sankey(paths, name)
            sankey_html(s, out / f"funnel_{name}.html")
            sankey_png(s, out / f"funnel_{name}.png")
    return fmd


def write_table_report(settings: StudySettings, table: Table) -> tuple[list[dict], str,
                                                                        dict[str, RowData]]:
    """Write one table's files; return its row dicts, its markdown and its row data."""
    out = table_dir(settings, table)
    rows, init = table_data(settings, table)
    states = {r.name: row_status(settings, table, r).state.split(":")[0]  # reasons: status=true
              for r in table.rows.values()}
    entries = table_rows(table, rows, init, states)
    md = write_table(table, entries, rule_of(settings, table), out)
    if rows:
        md += "\n\n" + write_failure_analysis(table, rows, out)
    forest_plot(forest_entries(entries), out / "forest.png")
    dose_plot(table, entries, out / "dose_response.png")
    return entries, md, rows


def write_report(settings: StudySettings, tables: list[Table], all_tables: list[Table],
                 results_doc: Path | None, readme: Path | None = None) -> str:
    """Write the reports of ``tables`` and the findings judged on every table's results;
    return the markdown of the findings and of every table written so far (also written to
    ``results_doc`` when given, and the rows with results and the findings run so far
    into ``readme``'s study block when given)."""
    data, every, totals = {}, [], {}
    for table in tables:
        write_table_report(settings, table)
    for table in all_tables:  # findings compare rows across tables
        rows, init = table_data(settings, table)
        data.update({f"{table.name}/{n}": d for n, d in rows.items()})
        every += table_rows(table, rows, init, {})
        totals[table.name] = len(wanted_episodes(split_of(settings, table), settings.episodes))
    root = study_root(settings)
    root.mkdir(parents=True, exist_ok=True)
    judged = judge_findings(load_findings(), data)
    fmd = findings_markdown(judged)
    (root / "findings.md").write_text(fmd + "\n")
    (root / "findings.json").write_text(json.dumps(judged, indent=1))
    forest = forest_plot(forest_entries(every), root / "forest.png")  # every table's rows
    parts, doses = [], {}
    for table in all_tables:
        out = table_dir(settings, table)
        parts += [(out / f).read_text().strip() for f in ("table.md", "failures.md")
                  if (out / f).exists()]
        if (out / "dose_response.png").exists():
            doses[f"results_dose_{table.name}.png"] = out / "dose_response.png"
            parts.append(f"![Dose-response of {table.title}](results_dose_{table.name}.png)")
    figures = (f"Figures: `{root}/forest.png` (every table's paired SR / SPL differences), "
               f"and per table `{root}/<table>/forest.png`, `dose_response.png` (a table whose "
               "rows carry a dose), `sankey_<row>.html` / `.png` "
               "(the reference row's episode outcomes -> the row's), `funnel_<row>.html` / "
               "`.png` (goal seen? -> reached? -> stopped right?; PNGs drawn with "
               "matplotlib), `failures.md`.")
    doc = "\n\n".join(["## Findings, judged", fmd, figures, "## Tables", *parts])
    if results_doc is not None:
        results_doc.parent.mkdir(parents=True, exist_ok=True)
        for name, png in doses.items():
            shutil.copyfile(png, results_doc.parent / name)
        if forest is not None:  # none until some row has its reference's episodes
            shutil.copyfile(forest, results_doc.parent / "results_forest.png")
            doc = doc.replace("## Tables", "![Paired SR and SPL differences of every table's "
                              "rows to their reference](results_forest.png)\n\n## Tables", 1)
        results_doc.write_text(
            "# Results of the study\n\n<!-- generated by `python recipes/study.py table=all "
            f"report=true` from {root}/; do not edit by hand -->\n\n" + doc + "\n")
    if readme is not None:
        readme.write_text(replace_block(readme.read_text(), study_block(every, judged, totals)))
    return doc
