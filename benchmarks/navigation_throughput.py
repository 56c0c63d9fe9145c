"""End-to-end navigation throughput: low-level steps/s and each stage's share.

    python benchmarks/navigation_throughput.py          # table + results/navigation_throughput.txt
    python benchmarks/navigation_throughput.py --quick

The default evaluation chain (gt detector, Frontier policy, all enhancements) on
``val`` episodes, B in {8, 16}, local map M in {240, 480}: ``--warmup`` macro steps
first (maps fill up, replanning settles), then ``--steps`` timed macro steps of 25
low-level steps. Stage shares come from wall-clock timers around each stage's method
(render, detect, map, plan (planner incl. replanning), policy, rest: env physics,
enhancements, TensorDict bookkeeping). The renderer runs eager (``--compile`` for
``torch.compile``).
"""

from __future__ import annotations

import argparse
import os
import time
from collections import defaultdict
from pathlib import Path

import torch
from report import machine, write_report

from torchnav.chains import NavigationOptions, goal_policy, navigation_env
from torchnav.nav.local_planner import LocalPlanner
from torchnav.perception.detect import Detect
from torchnav.perception.semantic_map import SemanticMap
from torchnav.sim.render_rgbd import RenderRGBD
from torchnav.sim.scene_store import SceneStore

RESULTS = Path(__file__).parent / "results" / "navigation_throughput.txt"
STAGES = {RenderRGBD: ("render", ("_call", "_reset")), Detect: ("detect", ("_call", "_reset")),
          SemanticMap: ("map", ("_call", "_reset")), LocalPlanner: ("plan", ("_inv_call",))}


def _timed(fn, bucket: dict, name: str):
    def wrapper(*args, **kwargs):
        t = time.perf_counter()
        out = fn(*args, **kwargs)
        bucket[name] += time.perf_counter() - t
        return out
    return wrapper


def measure(batch: int, map_size: int, warmup: int, steps: int, compile: bool,
            store: SceneStore) -> dict:
    """Return steps/s and seconds per stage for one configuration."""
    env = navigation_env(NavigationOptions("val", num_envs=batch, map_size=map_size,
                                           compile=compile), store=store)
    spent: dict[str, float] = defaultdict(float)
    for t in env.base_env.env.transform:
        if type(t) in STAGES:
            name, methods = STAGES[type(t)]
            for m in methods:
                setattr(t, m, _timed(getattr(t, m), spent, name))
    policy = goal_policy("frontier", map_size)
    policy.forward = _timed(policy.forward, spent, "policy")
    td = env.reset()
    for _ in range(warmup):
        td = env.step(policy(td))["next"]
    spent.clear()
    executed = 0
    t0 = time.perf_counter()
    for _ in range(steps):
        out = env.step(policy(td))["next"]
        executed += int(out["macro_steps"].sum())
        done = out["done"].view(-1)
        td = env.reset(out.clone().set("_reset", done[:, None])) if bool(done.any()) else out
    wall = time.perf_counter() - t0
    return dict(steps_per_s=executed / wall, wall=wall, **spent)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--compile", action="store_true")
    ap.add_argument("--threads", type=int, default=min(2, os.cpu_count() or 1))
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    warmup, steps = (2, 2) if args.quick else (6, 6)
    store = SceneStore()
    rows = []
    for map_size in (240, 480):
        for batch in (8, 16):
            r = measure(batch, map_size, warmup, steps, args.compile, store)
            shares = {k: r.get(k, 0.0) / r["wall"] for k in ("render", "detect", "map", "plan",
                                                             "policy")}
            shares["rest"] = 1.0 - sum(shares.values())
            rows.append((batch, map_size, r["steps_per_s"], shares))
            print(rows[-1], flush=True)
    names = ["render", "detect", "map", "plan", "policy", "rest"]
    title = (f"torchnav navigation throughput ({machine()}, CPU, renderer "
             f"{'compiled' if args.compile else 'eager'}, gt detector, Frontier, all "
             "enhancements, val)")
    table = [[b, m, f"{v:.0f}"] + [f"{s[n]:.0%}" for n in names] for b, m, v, s in rows]
    print(write_report(RESULTS, title, ["B", "M", "low-level steps/s"] + names, table))
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
