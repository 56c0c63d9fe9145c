"""Evaluate the geodesic oracle on a split with rendering on, print the metrics table
and the env's throughput, and write a picture of one episode.

    python recipes/oracle_eval.py                 # val_mini, 8 parallel envs
    python recipes/oracle_eval.py --split val     # the full 1000-episode split

The oracle reads the privileged distance field: this is the benchmark's sanity check
(episodes solvable, metrics consistent). The agents are evaluated by
``recipes/evaluate.py``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch
from torchrl.envs import TransformedEnv

from torchnav.eval.metrics import episode_metrics, summarize
from torchnav.eval.runner import run_episodes, traces
from torchnav.eval.table import markdown_table
from torchnav.nav.oracle import GeodesicOracle
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD
from torchnav.viz.episode_picture import episode_picture
from torchnav.viz.house_picture import save_png


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", default="val_mini")
    ap.add_argument("--num-envs", type=int, default=8)
    ap.add_argument("--no-render", action="store_true", help="skip RGB-D rendering")
    ap.add_argument("--out", type=Path, default=Path("outputs"))
    args = ap.parse_args()
    torch.set_num_threads(2)
    base = ObjectNavEnv(args.split, num_envs=args.num_envs)
    env = base if args.no_render else TransformedEnv(base, RenderRGBD())
    n = len(base.source)
    for sid in sorted({e.scene_id for e in base.source.episodes}):  # build fields up front
        for ep in base.source.episodes:
            if ep.scene_id == sid:
                base.store.goal_field(sid, ep.goal, ep.floor_id)
    t0 = time.perf_counter()
    records = run_episodes(env, GeodesicOracle(base), n)
    wall = time.perf_counter() - t0
    steps = sum(r.num_steps for r in records)
    per = episode_metrics(traces(records))
    summary = summarize(per)
    table = markdown_table([dict(summary, name=f"oracle / {args.split}")])
    print(table)
    print(f"\n{n} episodes, {steps} low-level steps in {wall:.1f} s: "
          f"{steps / wall:.0f} env steps/s with B={args.num_envs}"
          f"{' (no rendering)' if args.no_render else ' (rendering 160x120 RGB-D + labels)'}")
    out = args.out / f"oracle_{args.split}"
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.md").write_text(table + "\n")
    with open(out / "episodes.jsonl", "w") as f:
        for i, r in enumerate(records):
            row = {"episode_id": r.episode_id, "scene_id": r.scene_id,
                   "category": r.object_category, "steps": r.num_steps,
                   "path_length": float(r.path_length[-1])}
            row.update({k: float(v[i]) for k, v in per.items()})
            f.write(json.dumps(row) + "\n")
    print(f"wrote {out}/summary.md and {out}/episodes.jsonl")
    if not args.no_render:
        save_png(out / "episode.png", episode_picture(args.split, 0))
        print(f"wrote {out}/episode.png")


if __name__ == "__main__":
    main()
