"""Where a PPO training iteration's time goes: stages of collection and update, profiled.

    python benchmarks/train_profile.py                       # semexp and resnet18, 1 worker
    python benchmarks/train_profile.py --networks semexp --iterations 3 --horizon 20

Runs ``train_ab.py``'s training loop (one worker, one thread, the renderer compiled),
warms up for one iteration (not profiled), then profiles ``--iterations`` iterations
with cProfile, collection and update apart, and reports each stage's inclusive seconds
per iteration and its share of the iteration: the env chain's transforms (render,
detector, map, trace recorder, planner, simulator step; those of the per-iteration
resets included), the policy's map encoding and trunk forward pass in collection, and the
update's no-grad advantage pass, forward, backward and optimizer step; ``other`` is the
rest (TorchRL's collector and transform plumbing, tensordict copies). cProfile slows
Python-heavy code more than kernels, so shares are a guide, not a clock. Writes
``benchmarks/results/train_profile.txt``.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from report import machine, write_report  # noqa: E402
from train_ab import TrainingLoop  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "train_profile.txt"

# stage -> the functions whose inclusive time it is: (path suffix, function name)
COLLECTION = {
    "render": [("sim/render_rgbd.py", "_render")],
    "detector": [("perception/detect.py", "_call"), ("perception/detect.py", "_reset")],
    "semantic map": [("perception/semantic_map.py", "_call"),
                     ("perception/semantic_map.py", "_reset")],
    "trace recorder": [("eval/trace_recorder.py", "_call"),
                       ("eval/trace_recorder.py", "_reset")],
    "planner": [("nav/local_planner.py", "_inv_call"), ("nav/local_planner.py", "_reset")],
    "simulator step/reset": [("sim/env.py", "_step"), ("sim/env.py", "_reset")],
    "map encoding (MapObservation)": [("perception/map_observation.py", "_encode")],
    "policy forward (trunk)": [("policy/map_encoder.py", "forward")],
}
UPDATE = {
    "advantages (no-grad trunk on obs and on next obs at row and episode ends, GAE)": [
        ("policy/ppo_update.py", "advantages")],
    "loss forward (trunk with grad, heads)": [("policy/ppo_update.py", "losses")],
    "backward": [("torch/_tensor.py", "backward")],
    "optimizer step + grad clip": [("torch/optim/adam.py", "step"),
                                   ("torch/nn/utils/clip_grad.py", "clip_grad_norm_")],
}


def stage_seconds(stats: pstats.Stats, stages: dict) -> dict[str, float]:
    """Return the summed inclusive seconds of each stage's functions in ``stats``."""
    out = dict.fromkeys(stages, 0.0)
    for (path, _, func), (_, _, _, cum, _) in stats.stats.items():
        for stage, targets in stages.items():
            if any(path.endswith(p) and func == f for p, f in targets):
                out[stage] += cum
    return out


def profile(network: str, envs: int, scenes: int, horizon: int, iterations: int
            ) -> tuple[list[list], float, float]:
    """Return the stage rows of one network and its collection and update seconds per
    profiled iteration."""
    loop = TrainingLoop(network, 1, envs, scenes, horizon, threads=1)
    loop.iteration()
    prof = {"collection": cProfile.Profile(), "update": cProfile.Profile()}
    wall = {"collection": 0.0, "update": 0.0}
    for _ in range(iterations):
        t0 = time.perf_counter()
        prof["collection"].enable()
        batch = loop.collect()
        prof["collection"].disable()
        t1 = time.perf_counter()
        prof["update"].enable()
        loop.update(batch)
        prof["update"].disable()
        wall["collection"] += t1 - t0
        wall["update"] += time.perf_counter() - t1
    loop.collector.shutdown()
    total = sum(wall.values())
    rows = []
    for phase, stages in (("collection", COLLECTION), ("update", UPDATE)):
        secs = stage_seconds(pstats.Stats(prof[phase]), stages)
        secs["other"] = wall[phase] - sum(secs.values())
        rows.append([network, f"**{phase}**", f"{wall[phase] / iterations:.2f}",
                     f"{wall[phase] / total:.0%}"])
        rows += [[network, stage, f"{s / iterations:.2f}", f"{s / total:.0%}"]
                 for stage, s in secs.items()]
    return rows, wall["collection"] / iterations, wall["update"] / iterations


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--networks", nargs="+", default=["semexp", "resnet18"])
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--scenes", type=int, default=4)
    ap.add_argument("--horizon", type=int, default=8)
    ap.add_argument("--iterations", type=int, default=2)
    args = ap.parse_args()
    rows = []
    for net in args.networks:
        rows += profile(net, args.envs, args.scenes, args.horizon, args.iterations)[0]
        print("\n".join(" | ".join(r) for r in rows), flush=True)
    title = (f"training iteration profile (cProfile, inclusive s per iteration), "
             f"{machine()}, 1 worker, {args.envs} envs on {args.scenes} train houses, "
             f"horizon {args.horizon} x 25, renderer compiled, {args.iterations} profiled "
             "iterations after one of warm-up")
    print(write_report(RESULTS, title, ["network", "stage", "s / iteration",
                                        "share of iteration"], rows))


if __name__ == "__main__":
    main()
