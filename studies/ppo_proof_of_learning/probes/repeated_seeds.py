"""SR and SPL of stochastic goal policies over several seeds of one small split, pooled.

    python studies/ppo_proof_of_learning/probes/repeated_seeds.py \
        --policy before=outputs/train/<run>/policy_init.pt \
        --policy after=outputs/train/<run>/policy.pt
    # table + results/repeated_seeds_val_mini_none_s0-4.{txt,png}

A sampled policy's SR on 50 episodes is one draw of its action noise: run 14's policies
and random goal move by 0.08-0.16 across 10 seeds. This runs an evaluation
(:func:`torchnav.evaluation.evaluate`, as ``recipes/evaluate.py`` does) for every
``--policy`` (a policy.pt, ``policy=rl``, actions sampled) and for the random-goal policy
at seeds ``--first-seed`` .. ``--first-seed`` + ``--seeds`` - 1 on ``--split`` with
``--enhance`` (default: none, as PPO trains), each run in ``--out``/<name>-s<seed> (a run
already there is resumed, not redone). An episode's value is its mean over the seeds, so
the table's CIs and paired sign tests (:mod:`torchnav.eval.paired`) count episodes, not
runs. The picture shows every seed's SR beside the pooled one.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from study import RESULTS, compose_config, machine, write_report

from torchnav.eval.paired import compare, episode_means, pooled_summary
from torchnav.evaluation import evaluate
from torchnav.sim.scene_store import SceneStore


def seed_runs(policies: dict[str, list[str]], seeds: range, out: Path, split: str,
              enhance: str, threads: int) -> dict[str, list[Path]]:
    """Return {name: [run dir per seed]} after running (or resuming) every evaluation;
    ``policies`` maps names to ``recipes/evaluate.py`` overrides."""
    store, runs = SceneStore(), {}
    for name, overrides in policies.items():
        runs[name] = []
        for seed in seeds:
            run_dir = out / f"{name}-s{seed}"
            cfg = compose_config("evaluate", [
                *overrides, f"eval={split}", f"enhance={enhance}", f"seed={seed}",
                f"out_dir={run_dir}", f"threads={threads}", "progress=false"])
            sr = evaluate(cfg, store).summary["SR"]
            print(f"{name}, seed {seed}: SR {sr:.3f}")
            runs[name].append(run_dir)
    return runs


def seed_srs(dirs: list[Path], episodes: list[int]) -> list[float]:
    """Return the SR of each run in ``dirs`` over ``episodes``."""
    return [sum(m[i] for i in episodes) / len(episodes) for m in map(episode_means, dirs)]


def seed_picture(path: Path, srs: dict[str, list[float]], pooled: dict[str, float]) -> None:
    """Write a PNG of each policy's SR at every seed (dots) and pooled (a bar)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(1.6 + 1.4 * len(srs), 3.2))
    for x, (name, values) in enumerate(srs.items()):
        ax.bar(x, pooled[name], width=0.6, color="0.85")
        offsets = [0.5 * (i / max(len(values) - 1, 1) - 0.5) for i in range(len(values))]
        ax.scatter([x + o for o in offsets], values, color="k", s=14, zorder=3)
    ax.set_xticks(range(len(srs)), list(srs))
    ax.set_ylabel("SR (dots: one seed each, in order;\nbar: pooled)")
    ax.set_ylim(0, 1)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=PATH")
    ap.add_argument("--seeds", type=int, default=5, help="how many seeds")
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--split", default="val_mini", help="an eval config: val_mini, val, ...")
    ap.add_argument("--enhance", default="none", help="an enhance config: none, all, ...")
    ap.add_argument("--out", type=Path, default=Path("outputs/eval/seeds"))
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    for a in args.policy:
        if "=" not in a or a.split("=", 1)[0] in ("", "random"):
            ap.error(f"--policy={a}: must be NAME=PATH with a NAME other than random "
                     "(the random-goal policy always runs, as random)")
    if args.seeds < 1:
        ap.error(f"--seeds={args.seeds}: must be at least 1")
    policies = {n: ["policy=rl", f"policy.checkpoint={p}"]
                for n, p in (a.split("=", 1) for a in args.policy)}
    policies["random"] = ["policy=random"]
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    runs = seed_runs(policies, seeds, args.out, args.split, args.enhance, args.threads)
    means = {n: episode_means(d) for n, d in runs.items()}
    episodes = sorted(set.intersection(*(set(m) for m in means.values())))
    summaries = {n: pooled_summary(d, episodes) for n, d in runs.items()}
    srs = {n: seed_srs(d, episodes) for n, d in runs.items()}
    rows = [[n, f"{s['SR']:.3f} ± {s['SR_ci']:.3f}", f"{s['SPL']:.3f} ± {s['SPL_ci']:.3f}",
             " ".join(f"{sr:.2f}" for sr in srs[n])]
            + ["-" if m == n else "{} / {} ({})".format(*compare(means[n], means[m]))
               for m in runs]
            for n, s in summaries.items()]
    title = (f"Goal policies on {args.split} ({len(episodes)} episodes) x seeds "
             f"{seeds.start}-{seeds.stop - 1}, enhance={args.enhance}, pooled per episode, "
             f"{machine()}")
    stem = RESULTS / f"repeated_seeds_{args.split}_{args.enhance}_s{seeds.start}-{seeds.stop - 1}"
    print(write_report(stem.with_suffix(".txt"), title,
                       ["policy", "SR", "SPL", "SR at each seed"]
                       + [f"won / lost vs {m} (p)" for m in runs], rows))
    seed_picture(stem.with_suffix(".png"), srs, {n: s["SR"] for n, s in summaries.items()})
    print(f"wrote {stem.with_suffix('.png')}")


if __name__ == "__main__":
    main()
