"""Throughput on one GPU: warm evaluation steps/s and training env-steps/s, device=cuda.

    python benchmarks/gpu_throughput.py            # table + results/gpu_throughput.txt
    python benchmarks/gpu_throughput.py --quick    # smaller rows, a first look
    python benchmarks/gpu_throughput.py --device cpu --quick  # the same code on the CPU

Evaluation: the study's chain (gt detector, Frontier, all enhancements, ``val``) with
everything on the device (the planner's fields by the torch relaxation), B in {64, 128},
M = 240: ``--warmup`` macro steps of 25 low-level steps (houses built, maps filled,
kernels compiled), then ``--steps`` timed ones; the warm-up time is reported apart.
Training: ``PPOTrainer`` with ``device=cuda`` (compressed map, continuous goals, reward
type 1, 1 worker) for SemExp's CNN and ResNet-18: the first iteration warms up, the
next ``--iterations`` are timed (collection + update). Rows that would overrun
``--budget`` seconds (default 270: the whole run stays under 5 minutes) are skipped and
marked so.

Without a CUDA GPU (and no ``--device cpu``) it prints one line saying so and exits
with status 2 (nothing measured, nothing written).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import torch
from report import machine, write_report

from torchnav.chains import NavigationOptions, goal_policy, navigation_env
from torchnav.policy.learning_curve import read_scalars
from torchnav.recipe_config import compose_config
from torchnav.sim.scene_store import SceneStore
from torchnav.training import PPOTrainer

RESULTS = Path(__file__).parent / "results" / "gpu_throughput.txt"
NO_GPU = 2  # exit status without a GPU


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def evaluation_row(batch: int, map_size: int, warmup: int, steps: int, device: torch.device,
                   compile: bool, store: SceneStore) -> dict:
    """Return warm low-level steps/s and the warm-up seconds of the evaluation chain."""
    t0 = time.perf_counter()
    env = navigation_env(NavigationOptions("val", num_envs=batch, map_size=map_size,
                                           compile=compile, device=device.type), store=store)
    policy = goal_policy("frontier", map_size)

    def step(td):
        out = env.step(policy(td))["next"]
        done = out["done"].view(-1)
        td = env.reset(out.clone().set("_reset", done[:, None])) if bool(done.any()) else out
        return td, out["macro_steps"].sum()

    td = env.reset()
    for _ in range(warmup):
        td, _ = step(td)
    _sync(device)
    t1 = time.perf_counter()
    executed = torch.zeros((), dtype=torch.long, device=device)
    for _ in range(steps):
        td, n = step(td)
        executed += n
    _sync(device)
    wall = time.perf_counter() - t1
    return {"steps_s": int(executed) / wall, "warmup_s": t1 - t0, "steps": int(executed)}


def training_row(network: str, envs: int, scenes: int, horizon: int, iterations: int,
                 device: torch.device, compile: bool) -> dict:
    """Return env-steps/s (collection + update) of PPO training and the warm-up seconds."""
    out = Path(tempfile.mkdtemp()) / "run"
    cfg = compose_config("train_ppo", [
        f"network={network}", "train.workers=1", f"train.num_envs={envs}",
        f"train.num_scenes={scenes}", f"train.horizon={horizon}",
        f"train.total_frames={envs * horizon * (1 + iterations)}", "train.eval_every=0",
        "progress=false", f"out_dir={out}", f"threads={torch.get_num_threads()}",
        f"device={device.type}", f"train.compile={str(compile).lower()}"])
    t0 = time.perf_counter()
    PPOTrainer(cfg).run()
    total = time.perf_counter() - t0
    logs = read_scalars(out / "logs")
    collect = sum(v for _, v in logs["collect_s"][1:])  # the first iteration warms up
    update = sum(v for _, v in logs["update_s"][1:])
    steps = logs["low_level_steps"][-1][1] - logs["low_level_steps"][0][1]
    return {"steps_s": steps / (collect + update), "warmup_s": total - collect - update,
            "steps": int(steps), "update_share": update / (collect + update)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", default="cuda", choices=["cuda", "cpu"])
    ap.add_argument("--quick", action="store_true", help="B 8, 1 + 1 macro steps, 4 envs")
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--envs", type=int, default=32, help="training envs")
    ap.add_argument("--horizon", type=int, default=4, help="training goal steps per iteration")
    ap.add_argument("--iterations", type=int, default=2, help="timed training iterations")
    ap.add_argument("--compile", action="store_true",
                    help="torch.compile the renderer (evaluation and training)")
    ap.add_argument("--budget", type=float, default=270.0, help="seconds for all rows")
    args = ap.parse_args()
    if args.device == "cuda" and not torch.cuda.is_available():
        print(f"gpu_throughput: no CUDA GPU visible to torch {torch.__version__} (CUDA build "
              f"{torch.version.cuda or 'none'}); nothing measured (exit {NO_GPU})")
        return NO_GPU
    device = torch.device(args.device)
    batches, envs = ((8,), 4) if args.quick else ((64, 128), args.envs)
    if args.quick:
        args.warmup, args.steps, args.horizon, args.iterations = 1, 1, 2, 1
    card = torch.cuda.get_device_name(device) if device.type == "cuda" else "CPU"
    start, store, rows = time.perf_counter(), SceneStore(), []
    jobs = [("evaluation", f"B={b}, M=240", lambda b=b: evaluation_row(
        b, 240, args.warmup, args.steps, device, args.compile, store)) for b in batches]
    jobs += [("training", f"{net}, {envs} envs", lambda net=net: training_row(
        net, envs, 4, args.horizon, args.iterations, device, args.compile))
        for net in ("semexp", "resnet18")]
    last = 0.0
    for kind, what, job in jobs:
        if time.perf_counter() - start + last > args.budget:
            rows.append([kind, what, "skipped (time)", "", "", ""])
            continue
        t = time.perf_counter()
        r = job()
        last = time.perf_counter() - t
        share = f"{r['update_share']:.0%}" if "update_share" in r else ""
        rows.append([kind, what, f"{r['steps_s']:.0f}", f"{r['warmup_s']:.1f}",
                     r["steps"], share])
        print(rows[-1], flush=True)
    title = (f"torchnav on {card} ({machine()}), device={device.type}, renderer "
             f"{'compiled' if args.compile else 'eager'}; evaluation: gt, Frontier, all "
             "enhancements, val; training: compressed map, continuous, 1 worker")
    path = RESULTS if not args.quick else RESULTS.with_suffix(".quick.txt")
    print(write_report(path, title, ["run", "configuration", "warm low-level steps/s",
                                     "warm-up s", "steps timed", "update share"], rows))
    print(f"wrote {path} in {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
