"""Training A/B: this checkout's PPO trainer against a git revision's, interleaved.

    python benchmarks/train_ab.py --base 7007aea                  # semexp, resnet18; 1, 2 workers
    python benchmarks/train_ab.py --base HEAD~1 --networks semexp --workers 1 --rounds 6

For each network and worker count, one worker process per tree (``PYTHONPATH`` set to
it, ``--threads`` torch threads) builds ``recipes/train_ppo.py``'s trainer as
``train_throughput.py`` does (``--envs`` envs on ``--scenes`` train houses, ``--horizon``
goal steps of 25 low-level steps per env and iteration, the renderer compiled, PPO with
SemExp's settings) and runs its first iteration: the warm-up (compilation, houses,
goal fields), reported apart. Then each round is one more iteration, collection and
PPO update timed as ``PPOTrainer.run`` times them, alternating between the trees so
load on the machine hits both alike. Env-steps/s = low-level steps / (collection +
update seconds). Both trees train from the same seed: their weights after every round
must be identical. Prints the per-round ratios with their median and spread and
appends a table to ``benchmarks/results/train_ab.txt``.
"""

from __future__ import annotations

import argparse
import hashlib
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import ab_trees as ab  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "train_ab.txt"


def weights_digest(module) -> str:
    """SHA-1 of a module's state dict (parameters and buffers, in order)."""
    h = hashlib.sha1()
    for name, value in module.state_dict().items():
        h.update(name.encode())
        h.update(value.detach().contiguous().numpy().tobytes())
    return h.hexdigest()


class TrainingLoop:
    """A trainer and its collector, stepped one iteration at a time the way
    ``PPOTrainer.run`` does (the reseeding, then the timed collection and update), with
    ``train_throughput.py``'s configuration; no logs, checkpoints or evaluations."""

    def __init__(self, network: str, workers: int, envs: int, scenes: int, horizon: int,
                 threads: int):
        import torch

        from torchnav.recipe_config import compose_config
        from torchnav.training import PPOTrainer
        torch.set_num_threads(threads)
        self.cfg = compose_config("train_ppo", [
            f"network={network}", f"train.workers={workers}", f"train.num_envs={envs}",
            f"train.num_scenes={scenes}", f"train.horizon={horizon}",
            f"train.total_frames={envs * horizon * 10_000}", "train.eval_every=0",
            "progress=false", f"out_dir={Path(tempfile.mkdtemp()) / 'run'}",
            f"threads={threads}"])
        self.trainer = PPOTrainer(self.cfg)
        self.collector = self.trainer._collector()
        self.batches = iter(self.collector)
        self.done = 0

    def collect(self):
        """Reseed the envs for the next iteration and return its batch."""
        from torchrl.collectors import Collector

        seed = self.cfg.seed + 1000 * self.done
        if isinstance(self.collector, Collector):
            self.collector.env.set_seed(seed)
        else:
            self.collector.set_seed(seed)
        return next(self.batches)

    def update(self, batch) -> None:
        """Run the PPO update on ``batch`` and send the weights to the collector."""
        self.trainer.update(batch)
        self.collector.update_policy_weights_()
        self.done += 1

    def iteration(self) -> tuple[int, float, float]:
        """Run one iteration; return its low-level steps, collection and update seconds."""
        from torchnav import keys

        t0 = time.perf_counter()
        batch = self.collect()
        t1 = time.perf_counter()
        self.update(batch)
        t2 = time.perf_counter()
        return int(batch["next", keys.MACRO_STEPS].sum()), t1 - t0, t2 - t1


def worker(network: str, workers: int, envs: int, scenes: int, horizon: int,
           threads: int) -> None:
    """Serve one training iteration per round asked for (see the module doc)."""
    t_start = time.perf_counter()
    loop = TrainingLoop(network, workers, envs, scenes, horizon, threads)
    low, collect, update = loop.iteration()

    def timed_round() -> dict:
        low, collect, update = loop.iteration()
        return dict(steps_per_s=low / (collect + update), collect_s=collect,
                    update_s=update, weights=weights_digest(loop.trainer.ac))

    ab.serve_rounds(dict(first_iteration_s=collect + update,
                      warm_s=time.perf_counter() - t_start), timed_round)
    loop.collector.shutdown()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", help="git revision to compare against")
    ap.add_argument("--networks", nargs="+", default=["semexp", "resnet18"])
    ap.add_argument("--workers", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--scenes", type=int, default=4)
    ap.add_argument("--horizon", type=int, default=8, help="goal steps per env and round")
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--network", help=argparse.SUPPRESS)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        return worker(args.network, args.workers[0], args.envs, args.scenes, args.horizon,
                      args.threads)
    if not args.base:
        ap.error("--base is required")
    lines = [
        f"# training A/B against {args.base} ({time.strftime('%Y-%m-%d %H:%M')}, "
        f"{args.threads} thread(s) per process, CPU, renderer compiled; {args.envs} envs "
        f"on {args.scenes} train houses, horizon {args.horizon} x 25 low-level steps; "
        f"warm-up: build + first iteration; {args.rounds} interleaved rounds of one "
        "iteration)", "",
        "| network | workers | base env-steps/s per round | this env-steps/s per round | "
        "this / base: median (spread) | this: update share | warm-up s (base, this) | "
        "first iteration s (base, this) | weights identical |",
        "|---|---|---|---|---|---|---|---|---|"]
    print("\n".join(lines), flush=True)
    with ab.base_tree(args.base) as base:
        for net in args.networks:
            for w in args.workers:
                argv = ["--network", net, "--workers", str(w), "--envs", str(args.envs),
                        "--scenes", str(args.scenes), "--horizon", str(args.horizon),
                        "--threads", str(args.threads)]
                warm, got = ab.interleaved(Path(__file__).resolve(),
                                           {"base": base, "this": ab.ROOT}, argv,
                                           args.rounds, args.threads)
                speed = {k: [r["steps_per_s"] for r in v] for k, v in got.items()}
                same = all(b["weights"] == t["weights"]
                           for b, t in zip(got["base"], got["this"], strict=True))
                share = statistics.median(r["update_s"] / (r["collect_s"] + r["update_s"])
                                          for r in got["this"])
                lines.append(
                    f"| {net} | {w} | {ab.per_round(speed['base'])} | "
                    f"{ab.per_round(speed['this'])} | "
                    f"{ab.ratio_summary(speed['this'], speed['base'])} | {share:.0%} | "
                    f"{warm['base']['warm_s']:.0f}, {warm['this']['warm_s']:.0f} | "
                    f"{warm['base']['first_iteration_s']:.0f}, "
                    f"{warm['this']['first_iteration_s']:.0f} | {same} |")
                print(lines[-1], flush=True)
    ab.append_table(RESULTS, lines)
    print(f"appended to {RESULTS}")


if __name__ == "__main__":
    main()
