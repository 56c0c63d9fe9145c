"""SemanticMap throughput: map updates (env-steps) per second.

    python benchmarks/mapping_throughput.py            # table + results/mapping_throughput.txt
    python benchmarks/mapping_throughput.py --quick    # fewer repetitions

Frames (depth, ground-truth semantics, pose) are rendered once from 16 envs walking
randomly in val houses at 160x120; the timed loop feeds them to ``SemanticMap._call``
only, at B in {1, 16}, M in {240, 480}, augmentation off and on (every piece), with
1 and 2 torch threads. The load average is printed with the table: the machine is
shared, and a busy second core slows two-thread runs by up to 10x.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import torch
from torchrl.envs import TransformedEnv

from torchnav import keys
from torchnav.perception.semantic_map import SemanticMap
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD

RESULTS = Path(__file__).parent / "results" / "mapping_throughput.txt"


def record(batch: int, steps: int) -> list:
    env = TransformedEnv(ObjectNavEnv("val", num_envs=batch, max_steps=10_000), RenderRGBD())
    g = torch.Generator().manual_seed(0)
    td = env.reset()
    frames = []
    for _ in range(steps):
        frames.append(td.select(keys.DEPTH, keys.SEMANTIC_GT, keys.POSE).clone())
        act = torch.multinomial(torch.tensor([0.0, 0.6, 0.2, 0.2]), batch, True, generator=g)
        td = env.step(td.set(keys.ACTION, act))["next"]
    return frames


def rate(frames: list, batch: int, size: int, augment: bool, reps: int) -> float:
    sm = SemanticMap(map_size=size, semantic_key=keys.SEMANTIC_GT, augment=augment)
    frames = [f[:batch].clone() for f in frames]
    sm._reset(None, frames[0].clone())
    for f in frames[:3]:
        sm._call(f.clone())
    t0 = time.perf_counter()
    n = 0
    for _ in range(reps):
        for f in frames:
            sm._call(f)
            n += 1
    return n * batch / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--threads", default="1,2", help="comma-separated torch thread counts")
    args = ap.parse_args()
    frames = record(16, 10 if args.quick else 25)
    rows = ["| threads | B | M | augment | env-steps/s | ms per batch step |",
            "|---|---|---|---|---|---|"]
    for threads in map(int, args.threads.split(",")):
        torch.set_num_threads(threads)
        for batch in (1, 16):
            for size in (240, 480):
                for augment in (False, True):
                    r = rate(frames, batch, size, augment, 1 if args.quick else 2)
                    rows.append(f"| {threads} | {batch} | {size} | {'on' if augment else 'off'} "
                                f"| {r:.0f} | {1e3 * batch / r:.1f} |")
                    print(rows[-1], flush=True)
    head = (f"SemanticMap throughput, 160x120 frames, {platform.processor() or 'cpu'}, "
            f"torch {torch.__version__}, load average {os.getloadavg()[0]:.1f} at the end")
    text = "\n".join([head, "", *rows, ""])
    print("\n" + text)
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(text)


if __name__ == "__main__":
    main()
