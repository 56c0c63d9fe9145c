"""Score people's trajectories with the agents' metric code; tables per participant.

A stored trajectory becomes the :class:`EpisodeRecord` the evaluation runner produces
for agents, and goes through the same :func:`traces`, :func:`episode_metrics` and
:func:`summarize` (SR, SPL, DTS and the dynamic-limit D-SR, D-SPL, D-DTS, with 95%
intervals). The table has one row per participant and a last row averaging the
participants (the mean of their per-participant values; the interval is across
participants), in :func:`markdown_table`'s format.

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

__all__ = ["episode_metrics_row", "mean_row", "participant_table", "score_records",
           "to_episode_record", "write_tables"]

_Z_95 = 1.96


def to_episode_record(rec: dict) -> EpisodeRecord:
    """Rebuild the runner's :class:`EpisodeRecord` from a stored trajectory."""
    dist = [math.inf if d is None else float(d) for d in rec["distance"]]
    return EpisodeRecord(
        int(rec["episode_index"]), str(rec["episode_id"]), str(rec["scene_id"]),
        str(rec["category"]), float(rec["geodesic_distance"]), bool(rec["success"]),
        torch.tensor(dist), torch.tensor([float(p) for p in rec["path_length"]]),
        stopped=bool(rec.get("stopped", False)), wrong_floor=bool(rec.get("wrong_floor", False)))


def episode_metrics_row(record: EpisodeRecord, max_steps: int = 500) -> dict[str, float]:
    """Per-episode metrics of one record (``success``, ``spl``, ..., ``dynamic_limit``)."""
    per = episode_metrics(traces([record]), max_steps=max_steps)
    return {k: float(v[0]) for k, v in per.items()}


def score_records(records: list[dict], max_steps: int = 500) -> dict[str, float]:
    """Summary (SR, SPL, DTS, D-SR, D-SPL, D-DTS, their ``_ci`` and ``episodes``)."""
    if not records:
        raise ValueError("records: no episodes to score")
    per = episode_metrics(traces([to_episode_record(r) for r in records]),
                          max_steps=max_steps)
    return summarize({k: per[k] for k in METRIC_NAMES})


def mean_row(rows: list[dict], name: str = "mean over participants") -> dict:
    """Average per-participant summaries; ``_ci`` is 1.96 std / sqrt(P) across them.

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
        std = float(v.std(correction=1)) if len(vals) > 1 else 0.0
        out[f"{c}_ci"] = _Z_95 * std / math.sqrt(len(vals))
    return out


def participant_table(root: str | Path, mode: str = "evaluation",
                      max_steps: int = 500) -> tuple[str, list[dict]]:
    """Markdown table and summary rows of every participant with finished episodes."""
    rows = []
    for pid in list_participants(root, mode):
        records = ParticipantStore(root, mode, pid).records()
        if records:
            rows.append(dict(score_records(records, max_steps), name=pid))
    if not rows:
        return "(no finished episodes)", []
    all_rows = rows + ([mean_row(rows)] if len(rows) > 1 else [])
    return markdown_table(all_rows), all_rows


def write_tables(root: str | Path, max_steps: int = 500) -> str:
    """Write ``<mode>_summary.md`` / ``.json`` under ``root`` for both modes; return them."""
    root = Path(root)
    out = []
    for mode in ("evaluation", "practice"):
        table, rows = participant_table(root, mode, max_steps)
        if rows:
            (root / f"{mode}_summary.md").write_text(table + "\n")
            (root / f"{mode}_summary.json").write_text(json.dumps(rows, indent=1))
        out.append(f"## {mode}\n\n{table}")
    return "\n\n".join(out)
