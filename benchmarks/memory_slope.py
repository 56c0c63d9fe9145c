"""Memory over long runs: RSS sampled through an evaluation and a training, and its slope.

    python benchmarks/memory_slope.py                  # 1000 val episodes, 100 iterations
    python benchmarks/memory_slope.py --episodes 100 --max-steps 50 --iterations 100
    python benchmarks/memory_slope.py --iterations 0 --eval "eval=test policy=frontier \
        mapping=m480 progress=false threads=1 out_dir=outputs/study/evals/..."  # a study row

Runs single-threaded in this process: ``evaluate`` on ``eval=val`` (``--episodes``
episodes, ``--envs`` envs, episodes of at most ``--max-steps`` low-level steps) and a
tiny PPO training (SemExp's CNN, 2 envs, horizon 2, ``--iterations`` iterations). A
thread reads the process's resident set size (``/proc/self/status``) every
``--every`` seconds with the progress at that moment (episodes recorded, iterations
done). ``--eval`` runs (or resumes) the evaluation those ``recipes/evaluate.py``
overrides name instead, full length, into their ``out_dir``: a study row's job measured
as it runs, so the reading costs no extra evaluation; with ``--samples FILE`` its samples
are also appended to FILE as they are taken, and ``--report FILE...`` reports the slope of
each such file (a run stopped before its end, or resumed: the samples of every part). The
slope is a least-squares line through the samples after the warm-up (the first
``--warmup`` share of the run): MB per 100 episodes and MB per 10 iterations. Flat (near
0) is the aim; the table also gives the RSS at the end of warm-up and at the end.
"""

from __future__ import annotations

import argparse
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path

import torch
from report import machine, write_report

from torchnav.evaluation import evaluate
from torchnav.recipe_config import compose_config
from torchnav.training import PPOTrainer

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "memory_slope.txt"
HEADER = ["run", "size", "slope", "RSS after warm-up MB", "RSS at end MB", "peak MB", "samples"]


def rss_mb() -> float:
    """Return this process's resident set size in MB (VmRSS)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def sampled(run: Callable[[], None], progress: Callable[[], int], every: float,
            log: Path | None = None) -> list[tuple[int, float]]:
    """Run ``run()`` while a thread samples (progress, RSS MB) every ``every`` s (each
    also appended to ``log`` as a ``progress,MB`` line when given)."""
    samples: list[tuple[int, float]] = []
    stop = threading.Event()

    def sample() -> None:
        while not stop.wait(every):
            samples.append((progress(), rss_mb()))
            if log is not None:
                with log.open("a") as f:
                    f.write(f"{samples[-1][0]},{samples[-1][1]:.1f}\n")

    thread = threading.Thread(target=sample, daemon=True)
    thread.start()
    try:
        run()
    finally:
        stop.set()
        thread.join()
    samples.append((progress(), rss_mb()))
    return samples


def slope(samples: list[tuple[int, float]], total: int, warmup: float) -> dict:
    """Return the least-squares MB per unit of progress after the warm-up, the RSS at
    the end of warm-up and at the end."""
    after = [(x, y) for x, y in samples if x >= warmup * total]
    x = torch.tensor([float(a) for a, _ in after], dtype=torch.float64)
    y = torch.tensor([b for _, b in after], dtype=torch.float64)
    xc = x - x.mean()
    per = float((xc * (y - y.mean())).sum() / (xc * xc).sum()) if len(after) > 1 else 0.0
    return {"per": per, "start": float(y[0]), "end": float(y[-1]), "samples": len(after),
            "peak": max(b for _, b in samples)}


def table_row(run: str, size: str, fit: dict, per: int, unit: str) -> list:
    """Return the results row of a :func:`slope` fit: its slope in MB per ``per`` ``unit``."""
    return [run, size, f"{per * fit['per']:+.1f} MB / {per} {unit}", f"{fit['start']:.0f}",
            f"{fit['end']:.0f}", f"{fit['peak']:.0f}", fit["samples"]]


def logged_samples(path: Path) -> list[tuple[int, float]]:
    """Return the (progress, RSS MB) samples of a ``--samples`` file."""
    rows = [line.split(",") for line in path.read_text().splitlines() if line.strip()]
    return [(int(a), float(b)) for a, b in rows]


def evaluation(overrides: list[str], every: float, log: Path | None = None) -> list:
    cfg = compose_config("evaluate", overrides)
    out = Path(cfg.out_dir)

    def done() -> int:
        path = out / "episodes.jsonl"
        return path.read_text().count("\n") if path.exists() else 0

    return sampled(lambda: evaluate(cfg), done, every, log)


def training(iterations: int, every: float) -> list:
    out = Path(tempfile.mkdtemp()) / "train"
    cfg = compose_config("train_ppo", [
        "network=semexp", "train.num_envs=2", "train.horizon=2", "train.macro_steps=5",
        "train.max_steps=10", "train.num_scenes=2", "train.eval_every=0",
        "train.ppo.minibatch=2", "train.compile=false", f"train.total_frames={4 * iterations}",
        "train.checkpoint_every=10", "progress=false", "threads=1", f"out_dir={out}"])
    trainer = PPOTrainer(cfg)
    return sampled(trainer.run, lambda: trainer.iteration, every)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=1000, help="evaluation episodes (val)")
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--max-steps", type=int, default=500, help="low-level steps per episode")
    ap.add_argument("--iterations", type=int, default=100, help="training iterations")
    ap.add_argument("--warmup", type=float, default=0.2, help="share of a run left out")
    ap.add_argument("--every", type=float, default=1.0, help="seconds between samples")
    ap.add_argument("--eval", default="", help="evaluate.py overrides of the evaluation "
                    "to measure instead (with out_dir=; --episodes, --envs, --max-steps unused)")
    ap.add_argument("--samples", type=Path, help="append the evaluation's samples here")
    ap.add_argument("--report", type=Path, nargs="+", help="report the slope of --samples files")
    args = ap.parse_args()
    torch.set_num_threads(1)
    if args.report:
        rows = []
        for path in args.report:
            samples = logged_samples(path)  # the warm-up: a share of this file's episodes
            done = [(x - samples[0][0], y) for x, y in samples]
            ev = slope(done, done[-1][0], args.warmup)
            rows.append(table_row(f"evaluation ({path.name})",
                                  f"episodes {samples[0][0]}..{samples[-1][0]}", ev, 100,
                                  "episodes"))
        title = f"RSS slope after a {args.warmup:.0%} warm-up, --samples files, {machine()}, CPU"
        print(write_report(RESULTS, title, HEADER, rows))
        return
    overrides = args.eval.split() or [
        "eval=val", f"eval.num_episodes={args.episodes}", f"eval.num_envs={args.envs}",
        f"eval.max_steps={args.max_steps}", "eval.compile=false", "progress=false",
        "threads=1", f"out_dir={Path(tempfile.mkdtemp()) / 'eval'}"]
    cfg = compose_config("evaluate", overrides)
    episodes = cfg.eval.num_episodes or args.episodes
    ev = slope(evaluation(overrides, args.every, args.samples), episodes, args.warmup)
    size = (" ".join(o for o in overrides if not o.startswith(("out_dir", "progress")))
            if args.eval else f"{args.episodes} episodes, B={args.envs}, <= {args.max_steps} steps")
    rows = [table_row(f"evaluation ({cfg.eval.split})", size, ev, 100, "episodes")]
    if args.iterations:
        tr = slope(training(args.iterations, args.every), args.iterations, args.warmup)
        rows.append(table_row("training (semexp, 2 envs)", f"{args.iterations} iterations",
                              tr, 10, "iterations"))
    title = (f"RSS slope after a {args.warmup:.0%} warm-up, one process, {machine()}, CPU")
    print(write_report(RESULTS, title, HEADER, rows))


if __name__ == "__main__":
    main()
