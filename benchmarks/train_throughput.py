"""PPO training throughput: low-level env-steps/s, collection and update together.

    python benchmarks/train_throughput.py            # table + results/train_throughput.txt
    python benchmarks/train_throughput.py --quick

Runs ``recipes/train_ppo.py``'s trainer (compressed map, continuous goals, reward type
1, gt detector, no test-time strategies in the training envs: ``train.enhance``'s
default) for each backbone in {ResNet-18, ViT-Base (16
patches), SemExp's CNN} and each worker count in {1, 2}: ``--envs`` envs on ``--scenes``
train houses, ``--horizon`` goal steps of 25 low-level steps per env and iteration,
PPO with SemExp's settings (4 epochs, minibatch 32). The first iteration warms up
(houses are built, goal fields computed) and is not timed; the next ``--iterations``
are. Env-steps/s = low-level steps / (collection + update seconds); the collection and
update shares are reported too. SemExp's reference: about 46 frames/s on 5 GPUs.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import torch
from report import machine, write_report

from torchnav.policy.learning_curve import read_scalars
from torchnav.recipe_config import compose_config
from torchnav.training import PPOTrainer

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "train_throughput.txt"


def measure(network: str, workers: int, envs: int, scenes: int, horizon: int,
            iterations: int) -> dict:
    """Return env-steps/s and the collection / update seconds of one configuration."""
    out = Path(tempfile.mkdtemp()) / "run"
    frames = envs * horizon * (1 + iterations)
    cfg = compose_config("train_ppo", [
        f"network={network}", f"train.workers={workers}", f"train.num_envs={envs}",
        f"train.num_scenes={scenes}", f"train.horizon={horizon}",
        f"train.total_frames={frames}", "train.eval_every=0", "progress=false",
        f"out_dir={out}", f"threads={torch.get_num_threads()}"])
    torch.set_num_threads(cfg.threads)
    PPOTrainer(cfg).run()
    logs = read_scalars(out / "logs")
    timed = slice(1, None)  # the first iteration warms up
    collect = sum(v for _, v in logs["collect_s"][timed])
    update = sum(v for _, v in logs["update_s"][timed])
    steps = logs["low_level_steps"][-1][1] - logs["low_level_steps"][0][1]
    return {"steps_s": steps / (collect + update), "collect": collect, "update": update,
            "steps": steps}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--scenes", type=int, default=4)
    ap.add_argument("--horizon", type=int, default=10)
    ap.add_argument("--iterations", type=int, default=2)
    ap.add_argument("--networks", nargs="+", default=["resnet18", "vit", "semexp"])
    ap.add_argument("--workers", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--quick", action="store_true", help="2 envs, horizon 2, 1 iteration")
    args = ap.parse_args()
    if args.quick:
        args.envs, args.horizon, args.iterations, args.scenes = 2, 2, 1, 1
    threads = torch.get_num_threads()
    rows = []
    for net in args.networks:
        for w in args.workers:
            r = measure(net, w, args.envs, args.scenes, args.horizon, args.iterations)
            torch.set_num_threads(threads)
            share = r["update"] / (r["collect"] + r["update"])
            rows.append([net, w, args.envs, f"{r['steps_s']:.1f}", f"{r['steps']:.0f}",
                         f"{r['collect']:.1f}", f"{r['update']:.1f}", f"{share:.0%}"])
            print(rows[-1], flush=True)
    title = (f"PPO training throughput (low-level env-steps/s), {machine()}, CPU, "
             f"horizon {args.horizon} x 25, {args.iterations} timed iterations")
    print(write_report(RESULTS if not args.quick else RESULTS.with_suffix(".quick.txt"),
                       title, ["network", "workers", "envs", "env-steps/s", "steps timed",
                               "collect s", "update s", "update share"], rows))


if __name__ == "__main__":
    main()
