"""Score people's trajectories with the agents' metric code; tables per participant.

A stored trajectory becomes the :class:`EpisodeRecord` the evaluation runner produces
for agents, and goes through the same :func:`traces`, :func:`episode_metrics` and
:func:`summarize` (SR, SPL, DTS and the dynamic-limit D-SR, D-SPL, D-DTS, with 95%
intervals). The table has one row per participant, with the episodes played out of
the mode's episodes (``5 of 8``), and a last row averaging the participants who played
them all (the mean of their per-participant values; the interval is across them); the
others are named under the table. A value from one episode (or one participant) has no
interval: its episodes cell says ``n = 1``. The format is :func:`markdown_table`'s.

>>> rec = {"episode_index": 0, "episode_id": "val-0000", "scene_id": "s", "category": "tv",
...        "geodesic_distance": 0.5, "success": True, "stopped": True,
...        "distance": [0.5, 0.25, 0.0, 0.0], "path_length": [0.0, 0.25, 0.5, 0.5]}
>>> s = score_records([rec])
>>> s["SR"], s["SPL"], s["DTS"], s["episodes"]
(1.0, 1.0, 0.0, 1)
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import torch

from torchnav.eval.metrics import METRIC_NAMES, episode_metrics, summarize
from torchnav.eval.runner import EpisodeRecord, traces
from torchnav.eval.table import COLUMNS, markdown_table
from torchnav.human.participants import ParticipantStore, list_participants
from torchnav.human.protocol import Protocol

__all__ = ["episode_metrics_row", "mean_row", "participant_table", "score_records",
           "to_episode_record", "write_tables"]

_Z_95 = 1.96


def to_episode_record(rec: dict, source: str = "record") -> EpisodeRecord:
    """Rebuild the runner's :class:`EpisodeRecord` from a stored trajectory.

    A missing or ill-typed field raises ``ValueError`` naming ``source`` and the field.
    """
    field = "record"
    try:
        field = "distance"
        dist = [math.inf if d is None else float(d) for d in rec["distance"]]
        field = "path_length"
        path = [float(p) for p in rec["path_length"]]
        if len(dist) != len(path) or not dist:
            raise ValueError("distance and path_length differ in length or are empty")
        values = []
        for field, kind in (("episode_index", int), ("episode_id", str), ("scene_id", str),
                            ("category", str), ("geodesic_distance", float),
                            ("success", bool)):
            values.append(kind(rec[field]))
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{source}: damaged trajectory record, field {field!r} ({e!r}); "
                         "move it aside to score the others") from None
    return EpisodeRecord(*values, torch.tensor(dist), torch.tensor(path),
                         stopped=bool(rec.get("stopped", False)),
                         wrong_floor=bool(rec.get("wrong_floor", False)))


def episode_metrics_row(record: EpisodeRecord, max_steps: int = 500) -> dict[str, float]:
    """Per-episode metrics of one record (``success``, ``spl``, ..., ``dynamic_limit``)."""
    per = episode_metrics(traces([record]), max_steps=max_steps)
    return {k: float(v[0]) for k, v in per.items()}


def score_records(records: list[dict], max_steps: int = 500,
                  sources: list[str] | None = None) -> dict[str, float]:
    """Summary (SR, SPL, DTS, D-SR, D-SPL, D-DTS, their ``_ci`` and ``episodes``)."""
    if not records:
        raise ValueError("records: no episodes to score")
    names = sources or [f"record {i}" for i in range(len(records))]
    rebuilt = [to_episode_record(r, n) for r, n in zip(records, names, strict=True)]
    per = episode_metrics(traces(rebuilt), max_steps=max_steps)
    return summarize({k: per[k] for k in METRIC_NAMES})


def _without_interval(row: dict) -> dict:
    """``row`` with its intervals dropped: a single value has none (``n = 1``)."""
    return {k: v for k, v in row.items() if not k.endswith("_ci")}


def mean_row(rows: list[dict], name: str = "mean over participants") -> dict:
    """Average per-participant summaries; ``_ci`` is 1.96 std / sqrt(P) across them
    (none for a single participant).

    >>> mean_row([{"SR": 1.0, "episodes": 2}, {"SR": 0.5, "episodes": 2}])["SR"]
    0.75
    """
    out: dict = {"name": f"{name} ({len(rows)})", "episodes": sum(r["episodes"] for r in rows)}
    for c in COLUMNS:
        vals = [r[c] for r in rows if c in r]
        if len(vals) != len(rows) or not vals:
            continue
        v = torch.tensor(vals, dtype=torch.float64)
        out[c] = float(v.mean())
        if len(vals) > 1:
            out[f"{c}_ci"] = _Z_95 * float(v.std(correction=1)) / math.sqrt(len(vals))
    return out


def participant_table(root: str | Path, mode: str = "evaluation",
                      protocol: Protocol | None = None) -> tuple[str, list[dict]]:
    """Markdown table and summary rows of every participant with finished episodes.

    Rows hold ``played`` and ``total`` (episodes of the mode); the mean row averages
    the participants with ``played == total`` only, and the text names the others.
    """
    protocol = protocol or Protocol.load(root)
    total = len(protocol.episodes) if mode == "evaluation" else protocol.practice_episodes
    rows = []
    for pid in list_participants(root, mode):
        store = ParticipantStore(root, mode, pid)
        keys = sorted(store.played(), key=lambda k: int(k[1:]))
        if keys:
            records = [store.record(k) for k in keys]
            row = dict(score_records(records, protocol.max_steps,
                                     [str(store.dir / f"{k}.json") for k in keys]), name=pid)
            rows.append(dict(row, played=len(keys), total=total))
    if not rows:
        return "(no finished episodes)", []
    done = [r for r in rows if r["played"] >= total]
    shown = [dict(_without_interval(r) if r["played"] == 1 else r,
                  episodes=f"{r['played']} of {total}" + (" (n = 1)" if r["played"] == 1
                                                           else "")) for r in rows]
    notes = []
    if len(rows) > 1 and done:
        mean = mean_row(done, f"mean over participants who played all {total}")
        if len(done) == 1:
            mean["episodes"] = f"{mean['episodes']} (n = 1 participant)"
        shown.append(mean)
        rows.append(mean)
    elif len(rows) > 1:
        notes.append(f"No mean: no participant has played all {total} episodes yet.")
    left = [f"{r['name']} ({r['played']} of {total})" for r in rows
            if "played" in r and r["played"] < total]
    if left and done:
        notes.append("Not in the mean (not finished): " + ", ".join(left) + ".")
    return "\n\n".join([markdown_table(shown), *notes]), rows


def write_tables(root: str | Path) -> str:
    """Write ``<mode>_summary.md`` / ``.json`` under ``root`` for both modes; return them.

    Reads the study's ``protocol.json``; a damaged record raises ``ValueError`` naming it.
    """
    root = Path(root)
    protocol = Protocol.load(root)
    out = []
    for mode in ("evaluation", "practice"):
        table, rows = participant_table(root, mode, protocol)
        if rows:
            (root / f"{mode}_summary.md").write_text(table + "\n")
            (root / f"{mode}_summary.json").write_text(json.dumps(rows, indent=1))
        out.append(f"## {mode}\n\n{table}")
    return "\n\n".join(out)
