"""The summary files of an evaluation run, from the records of its ``ResultsStore``,
and tables of several runs' summaries.

``summary.md`` (the metrics table), ``summary.json`` / ``summary.csv`` (the same
figures with their 95 % intervals: ``<name>_ci`` over episodes and, where the records
name their scenes, ``<name>_ci_house`` resampling houses) and ``failures.json``
(episode outcome counts).

>>> import tempfile
>>> from pathlib import Path
>>> from torchnav.eval.results_store import ResultsStore
>>> store = ResultsStore(Path(tempfile.mkdtemp()), {"run": 1})
>>> store.append(dict(episode_index=0, success=1.0, spl=0.5, dts=0.0, d_success=1.0,
...                   d_spl=0.5, d_dts=0.0, failure="success"))
>>> summary, failures, table = write_summary(store, "demo")
>>> summary["SR"], summary["SPL"], failures
(1.0, 0.5, {'success': 1})
>>> results_table([store.dir, store.dir]).count("| demo | 1 | 1.000")  # a row per run
2
>>> sorted(p.name for p in store.dir.iterdir() if p.name.startswith(("summary", "fail")))
['failures.json', 'summary.csv', 'summary.json', 'summary.md']
"""

from __future__ import annotations

import csv
import json
from collections import Counter
from collections.abc import Collection
from pathlib import Path

import torch

from torchnav.eval.failures import FAILURE_MODES
from torchnav.eval.house_bootstrap import house_half_widths
from torchnav.eval.metrics import METRIC_NAMES, summarize
from torchnav.eval.results_store import ResultsStore
from torchnav.eval.table import markdown_table


def write_summary(store: ResultsStore, name: str, episodes: Collection[int] | None = None
                  ) -> tuple[dict, dict[str, int], str]:
    """Write summary.{md,csv,json} and failures.json from the stored records of the
    episode indices in ``episodes`` (all of them if None); return the summary, the
    failure counts and the markdown table."""
    rows = [store.records[i] for i in sorted(store.records) if episodes is None or i in episodes]
    per = {k: torch.tensor([r[k] for r in rows]) for k in METRIC_NAMES}
    summary = summarize(per)
    if all("scene_id" in r for r in rows):
        summary.update(house_half_widths(per, [r["scene_id"] for r in rows]))
    summary["name"] = name
    table = markdown_table([summary])
    out = store.dir
    (out / "summary.md").write_text(table + "\n")
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(summary))
        w.writeheader()
        w.writerow(summary)
    counts = Counter(r["failure"] for r in rows)
    failures = {m: counts.get(m, 0) for m in FAILURE_MODES if counts.get(m, 0)}
    (out / "failures.json").write_text(json.dumps(failures, indent=1))
    return summary, failures, table


def results_table(run_dirs: list[Path]) -> str:
    """Return the markdown table of the runs' ``summary.json`` files, one row each, in order;
    a run without one is named in a ``FileNotFoundError``."""
    missing = [str(d) for d in run_dirs if not (Path(d) / "summary.json").exists()]
    if missing:
        raise FileNotFoundError(f"no summary.json in {missing}: run recipes/evaluate.py "
                                "out_dir=<dir> first")
    return markdown_table([json.loads((Path(d) / "summary.json").read_text())
                           for d in run_dirs])
