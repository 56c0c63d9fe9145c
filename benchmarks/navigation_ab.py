"""Navigation A/B: this checkout's navigation loop against a git revision's, interleaved.

    python benchmarks/navigation_ab.py --base 8185fef                  # B = 16, M = 240
    python benchmarks/navigation_ab.py --base HEAD~1 --map-size 480 --rounds 6 --compile
    python benchmarks/navigation_ab.py --base HEAD~1 --map-size 480 --augment

One worker process per tree (``PYTHONPATH`` set to it) builds the default evaluation
chain (gt detector, Frontier, all enhancements, ``val``; ``--augment``: with the map
augmentation, ``mapping.augment=true``), takes ``--warmup`` macro steps
(compilation, maps filling up: the warm-up time, reported apart), then runs one timed
round of ``--steps`` macro steps each time the parent asks, alternating between the
trees, so load on the machine hits both alike. Both walk the same episodes from the same
seed: their poses after every round must be identical. Prints the warm low-level
steps/s per round, the median ratio with its spread (min..max over rounds), the warm-up
times and the renderer's compiled graphs, and writes
``benchmarks/results/navigation_ab.txt`` (appending: one table per configuration).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from ab_trees import (  # noqa: E402
    ROOT,
    append_table,
    base_tree,
    interleaved,
    per_round,
    ratio_summary,
    serve_rounds,
)

RESULTS = Path(__file__).parent / "results" / "navigation_ab.txt"


def compiled_graphs() -> int:
    """Graphs dynamo compiled in this process for the renderer module's functions."""
    import inspect

    from torch._dynamo.eval_frame import _debug_get_cache_entry_list

    from torchnav.sim import renderer
    return sum(len(_debug_get_cache_entry_list(f.__code__))
               for _, f in inspect.getmembers(renderer, inspect.isfunction)
               if f.__module__ == renderer.__name__)


def worker(batch: int, map_size: int, warmup: int, steps: int, compile: bool,
           threads: int, augment: bool) -> None:
    """Serve timed rounds on stdin/stdout: one JSON line per round asked for."""
    t_start = time.perf_counter()
    import torch

    from torchnav.chains import NavigationOptions, goal_policy, navigation_env
    torch.set_num_threads(threads)
    env = navigation_env(NavigationOptions("val", num_envs=batch, map_size=map_size,
                                           compile=compile, augment=augment))
    policy = goal_policy("frontier", map_size)
    td = env.reset()

    def step(td):
        out = env.step(policy(td))["next"]
        done = out["done"].view(-1)
        nxt = env.reset(out.clone().set("_reset", done[:, None])) if bool(done.any()) else out
        return nxt, int(out["macro_steps"].sum())

    td, _ = step(td)
    first = time.perf_counter() - t_start
    for _ in range(warmup - 1):
        td, _ = step(td)

    def timed_round() -> dict:
        nonlocal td
        executed, t0 = 0, time.perf_counter()
        for _ in range(steps):
            td, n = step(td)
            executed += n
        wall = time.perf_counter() - t0
        digest = hashlib.sha1(td["pose"].numpy().tobytes()).hexdigest()
        return dict(steps_per_s=executed / wall, pose=digest, graphs=compiled_graphs())

    serve_rounds(dict(first_step_s=first, warm_s=time.perf_counter() - t_start,
                      graphs=compiled_graphs()), timed_round)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", help="git revision to compare against")
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--map-size", type=int, default=240)
    ap.add_argument("--warmup", type=int, default=6, help="macro steps before timing")
    ap.add_argument("--steps", type=int, default=4, help="macro steps per timed round")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--compile", action="store_true", help="torch.compile the renderer")
    ap.add_argument("--augment", action="store_true", help="switch on the map augmentation")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        return worker(args.batch, args.map_size, args.warmup, args.steps, args.compile,
                      args.threads, args.augment)
    if not args.base:
        ap.error("--base is required")
    argv = ["--batch", str(args.batch), "--map-size", str(args.map_size), "--warmup",
            str(args.warmup), "--steps", str(args.steps), "--threads", str(args.threads)]
    argv += ["--compile"] * args.compile + ["--augment"] * args.augment
    with base_tree(args.base) as base:
        warm, got = interleaved(Path(__file__).resolve(), {"base": base, "this": ROOT}, argv,
                                args.rounds, args.threads)
    speed = {name: [r["steps_per_s"] for r in rows] for name, rows in got.items()}
    same = all(b["pose"] == t["pose"] for b, t in zip(got["base"], got["this"], strict=True))
    for name, rows in got.items():
        warm[name]["graphs_end"] = rows[-1]["graphs"]
    ratios = [t / b for t, b in zip(speed["this"], speed["base"], strict=True)]
    lines = [
        f"# navigation A/B against {args.base} ({time.strftime('%Y-%m-%d %H:%M')}, "
        f"{os.uname().machine}, {args.threads} thread(s) each, renderer "
        f"{'compiled' if args.compile else 'eager'}, gt detector, Frontier, all "
        f"enhancements{', map augmentation' if args.augment else ''}, val; B = {args.batch}, "
        f"M = {args.map_size}; {args.warmup} warm-up "
        f"macro steps, {args.rounds} interleaved rounds of {args.steps}; poses identical: "
        f"{same})", "",
        "| tree | warm low-level steps/s per round | median | first step (s) | warm (s) | "
        "renderer graphs (warm, end) |", "|---|---|---|---|---|---|"]
    for name in speed:
        w = warm[name]
        lines.append(f"| {name} | {per_round(speed[name])} | "
                     f"{statistics.median(speed[name]):.0f} | {w['first_step_s']:.0f} | "
                     f"{w['warm_s']:.0f} | {w['graphs']}, {w['graphs_end']} |")
    lines.append(f"| this / base | {per_round(ratios, 2)} | "
                 f"{ratio_summary(speed['this'], speed['base'])} | | | |")
    print(append_table(RESULTS, lines) + f"appended to {RESULTS}")
    if not same:
        raise SystemExit("poses differ between the trees")


if __name__ == "__main__":
    main()
