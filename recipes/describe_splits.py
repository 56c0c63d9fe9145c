"""Describe the benchmark's splits: houses, areas, rooms, distances, goal mix, and (given
evaluation runs) the success rate by start distance.

    python recipes/describe_splits.py                         # every shipped split
    python recipes/describe_splits.py --runs outputs/eval/val-frontier-gt-m240-all \
        outputs/eval/test-frontier-gt-m240-all --out benchmarks/results/split_distribution.txt

Prints markdown tables (the ones in ``docs/benchmark.md``).
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

import numpy as np
from tqdm import tqdm

from torchnav.categories import CATEGORIES, GOAL_CATEGORIES
from torchnav.eval.distance_bins import success_by_distance
from torchnav.eval.results_store import stored_records
from torchnav.sim.episodes import SPLITS, load_split
from torchnav.sim.scene_store import SceneStore


def split_table(store: SceneStore) -> str:
    """Return the markdown table of the shipped splits' houses and episodes."""
    goals = [CATEGORIES[c] for c in GOAL_CATEGORIES]
    lines = ["| split | houses (2-storey) | navigable m² per house: mean (range) | rooms per "
             "house | episodes | distance m: mean, median | > 10 m | > 15 m | "
             + " | ".join(goals) + " |", "|---" * (8 + len(goals)) + "|"]
    for name in SPLITS:
        split = load_split(name)
        area, rooms = [], []
        for sid in tqdm(sorted(split.scenes), desc=name, leave=False):
            data = store.scene(sid)
            area.append(data.grid.navigable_area())
            rooms.append(len(data.house.rooms))
        two = sum("-f2-" in s for s in split.scenes)
        row = [name, f"{len(split.scenes)} ({two})",
               f"{np.mean(area):.0f} ({min(area):.0f}-{max(area):.0f})", f"{np.mean(rooms):.1f}"]
        d = np.array([e.geodesic_distance for e in split.episodes])
        if d.size:
            mix = Counter(e.object_category for e in split.episodes)
            row += [str(d.size), f"{d.mean():.1f}, {np.median(d):.1f}",
                    f"{(d > 10).mean():.0%}", f"{(d > 15).mean():.0%}"]
            row += [f"{mix[g] / d.size:.2f}" for g in goals]
        else:
            row += ["drawn on the fly"] + ["-"] * (3 + len(goals))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def distance_table(runs: list[Path]) -> str:
    """Return the markdown table of each run's success rate by start distance."""
    header = None
    lines = []
    for run in runs:
        records, _, _ = stored_records((run / "episodes.jsonl").read_text())
        bins = success_by_distance(records.values())
        if header is None:
            header = ["| run | episodes | " + " | ".join(f"SR {b.label}" for b in bins) + " |",
                      "|---" * (2 + len(bins)) + "|"]
        cells = [f"{b.sr:.2f} ± {b.ci:.2f} (n={b.episodes})" if b.ci is not None else
                 (f"{b.sr:.2f} (n={b.episodes})" if b.sr is not None else "- (n=0)")
                 for b in bins]
        name = json.loads((run / "summary.json").read_text()).get("name", run.name)
        lines.append(f"| {name} | {len(records)} | " + " | ".join(cells) + " |")
    return "\n".join((header or []) + lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", nargs="*", type=Path, default=[],
                        help="evaluation out_dirs to tabulate SR by start distance for")
    parser.add_argument("--out", type=Path, help="also write the tables to this file")
    args = parser.parse_args()
    text = split_table(SceneStore(max_scenes=4))
    if args.runs:
        text += "\n\n" + distance_table(args.runs)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
