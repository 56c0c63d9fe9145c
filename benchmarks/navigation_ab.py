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
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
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
    print(json.dumps(dict(first_step_s=first, warm_s=time.perf_counter() - t_start,
                          graphs=compiled_graphs())), flush=True)
    for _ in sys.stdin:
        executed, t0 = 0, time.perf_counter()
        for _ in range(steps):
            td, n = step(td)
            executed += n
        wall = time.perf_counter() - t0
        digest = hashlib.sha1(td["pose"].numpy().tobytes()).hexdigest()
        print(json.dumps(dict(steps_per_s=executed / wall, pose=digest,
                              graphs=compiled_graphs())), flush=True)


def _start(tree: Path, args) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS=str(args.threads))
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", "--batch",
           str(args.batch), "--map-size", str(args.map_size), "--warmup", str(args.warmup),
           "--steps", str(args.steps), "--threads", str(args.threads)]
    cmd += ["--compile"] * args.compile + ["--augment"] * args.augment
    return subprocess.Popen(cmd, cwd=tree, env=env, stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)


def _read(proc: subprocess.Popen) -> dict:
    line = proc.stdout.readline()
    if not line:
        raise SystemExit(f"worker exited with status {proc.wait()}")
    return json.loads(line)


def _interleaved(trees: dict, args) -> tuple[dict, dict, bool]:
    """Return steps/s per round and the warm-up figures of each tree, and whether their
    poses agreed after every round."""
    procs, warm = {}, {}
    try:
        for name, tree in trees.items():  # one at a time: warm-ups do not overlap
            procs[name] = _start(tree, args)
            warm[name] = _read(procs[name])
        speed = {name: [] for name in trees}
        same = True
        for _ in range(args.rounds):
            poses = {}
            for name, proc in procs.items():
                proc.stdin.write("\n")
                proc.stdin.flush()
                got = _read(proc)
                speed[name].append(got["steps_per_s"])
                poses[name], warm[name]["graphs_end"] = got["pose"], got["graphs"]
            same &= poses["base"] == poses["this"]
    finally:
        for proc in procs.values():
            proc.stdin.close()
            proc.wait()
    return speed, warm, same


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
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base),
                        args.base], check=True, capture_output=True)
        try:
            speed, warm, same = _interleaved({"base": base, "this": ROOT}, args)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)],
                           check=True, capture_output=True)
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
        lines.append(f"| {name} | {', '.join(f'{x:.0f}' for x in speed[name])} | "
                     f"{statistics.median(speed[name]):.0f} | {w['first_step_s']:.0f} | "
                     f"{w['warm_s']:.0f} | {w['graphs']}, {w['graphs_end']} |")
    lines.append(f"| this / base | {', '.join(f'{r:.2f}' for r in ratios)} | "
                 f"{statistics.median(ratios):.2f} (spread {min(ratios):.2f}..{max(ratios):.2f})"
                 " | | | |")
    text = "\n".join(lines) + "\n"
    RESULTS.parent.mkdir(exist_ok=True)
    with RESULTS.open("a") as f:
        f.write(text + "\n")
    print(text + f"appended to {RESULTS}")
    if not same:
        raise SystemExit("poses differ between the trees")


if __name__ == "__main__":
    main()
