"""Evaluate a navigation chain on a benchmark split; print and save the metrics table.

    python recipes/evaluate.py                       # frontier + gt detector, val_mini
    python recipes/evaluate.py eval=val              # the full 1000-episode split
    python recipes/evaluate.py policy=corner enhance=no_untrap mapping=m480
    python recipes/evaluate.py policy=rl policy.checkpoint=outputs/train/<run>/policy.pt

Configuration: conf/evaluate.yaml and its groups. Results go to ``out_dir``:
``episodes.jsonl`` (one line per episode: id, category, metrics, steps, path length,
failure mode), ``summary.md`` / ``.csv`` / ``.json`` and ``failures.json``. A killed run
started again with the same configuration continues where it stopped and ends with
the same table; another configuration in the same ``out_dir`` is refused.
"""

from __future__ import annotations

import csv
import functools
import json
import time
from collections import Counter
from pathlib import Path

import hydra
import torch
from omegaconf import DictConfig, OmegaConf

from torchnav.eval.failures import FAILURE_MODES
from torchnav.eval.metrics import METRIC_NAMES, episode_metrics, summarize
from torchnav.eval.results_store import ResultsStore
from torchnav.eval.runner import iter_episodes, objectnav_env, traces
from torchnav.eval.table import markdown_table
from torchnav.nav.navigation_env import goal_policy, navigation_env
from torchnav.policy.actor_critic import ActorCritic
from torchnav.policy.checkpoint import load_actor_critic
from torchnav.policy.config_objects import navigation_options
from torchnav.policy.policy_env import policy_env
from torchnav.sim.scene_store import SceneStore
from torchnav.viz.episode_video import EpisodeVideo


def episode_row(rec) -> dict:
    """Return the JSON record of one finished episode."""
    per = episode_metrics(traces([rec]))
    row = {"episode_index": rec.episode_index, "episode_id": rec.episode_id,
           "scene_id": rec.scene_id, "category": rec.object_category,
           "geodesic_distance": rec.geodesic_distance, "steps": rec.num_steps,
           "path_length": float(rec.path_length[-1]), "failure": rec.failure}
    row.update({k: float(v[0]) for k, v in per.items()})
    return row


def write_summary(store: ResultsStore, name: str) -> str:
    """Write summary.{md,csv,json} and failures.json from every stored record."""
    rows = [store.records[i] for i in sorted(store.records)]
    per = {k: torch.tensor([r[k] for r in rows]) for k in METRIC_NAMES}
    summary = dict(summarize(per), name=name)
    table = markdown_table([summary])
    out = store.dir
    (out / "summary.md").write_text(table + "\n")
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(summary))
        w.writeheader()
        w.writerow(summary)
    counts = Counter(r["failure"] for r in rows)
    failures = {m: counts.get(m, 0) for m in FAILURE_MODES if counts.get(m, 0)}
    (out / "failures.json").write_text(json.dumps(failures, indent=1))
    return table + "\n\nepisode outcomes: " + ", ".join(f"{k} {v}" for k, v in failures.items())


def rl_policy(cfg: DictConfig) -> ActorCritic:
    """Return the trained actor-critic that ``policy=rl policy.checkpoint=...`` names."""
    if not cfg.policy.checkpoint:
        raise ValueError("policy=rl needs policy.checkpoint=<a policy.pt or checkpoint.pt "
                         "written by recipes/train_ppo.py>")
    ac = load_actor_critic(cfg.policy.checkpoint)
    if ac.spec.map_size != cfg.mapping.map_size:
        raise ValueError(f"mapping.map_size={cfg.mapping.map_size} but the checkpoint's "
                         f"network takes map_size={ac.spec.map_size}: pick that mapping")
    return ac.eval()


def evaluate(cfg: DictConfig, store: SceneStore | None = None) -> str:
    """Run (or resume) the evaluation ``cfg`` describes; return the printed report.

    ``store`` shares already built scenes between runs of one process."""
    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    e = cfg.eval
    run_cfg = OmegaConf.to_container(cfg, resolve=True)
    for k in ("progress", "threads"):  # how a run is watched, not what it computes
        run_cfg.pop(k)
    run_cfg["eval"].pop("num_episodes")  # a run may be extended
    results = ResultsStore(Path(cfg.out_dir), run_cfg)
    nav = dict(navigation_options(cfg, e.macro_steps, e.max_steps), replan=e.replan,
               compile=e.compile, video=e.video, store=store)
    if cfg.policy.name == "rl":
        ac = rl_policy(cfg)
        env = policy_env(ac.spec, e.split, e.num_envs, **nav)
        policy = functools.partial(ac.act, sample=cfg.policy.sample)
    else:
        env = navigation_env(e.split, e.num_envs, map_size=cfg.mapping.map_size, **nav)
        policy = goal_policy(cfg.policy.name, cfg.mapping.map_size, cfg.seed)
    source = objectnav_env(env).source
    total = len(source) if e.num_episodes is None else int(e.num_episodes)
    if not 0 < total <= len(source):
        raise ValueError(f"eval.num_episodes={e.num_episodes}: must be in 1..{len(source)}")
    source.skip = {i for i in results.done if i < total} | set(range(total, len(source)))
    todo = total - len(results.done & set(range(total)))
    if results.done:
        print(f"resuming {results.dir}: {total - todo} of {total} episodes already done")
    t0, steps = time.perf_counter(), 0
    if todo:
        for rec in iter_episodes(env, policy, todo, progress=cfg.progress):
            results.append(episode_row(rec))
            steps += rec.num_steps
    wall = time.perf_counter() - t0
    name = f"{cfg.policy.name} / {cfg.detector.name} / {cfg.mapping.name} / {cfg.enhance.name}"
    report = write_summary(results, f"{name} / {e.split}")
    if e.video:
        video = next(t for t in env.base_env.env.transform if isinstance(t, EpisodeVideo))
        if video.frames:
            written = video.write(results.dir / "episode.mp4")
            report += f"\nvideo of the first episode run: {written}"
    if todo:
        report += (f"\n\n{todo} episodes, {steps} low-level steps in {wall:.0f} s "
                   f"({steps / wall:.0f} steps/s, B={e.num_envs})")
    return report + f"\nwrote {results.dir}/summary.md, summary.csv, summary.json, episodes.jsonl"


@hydra.main(config_path="../conf", config_name="evaluate", version_base=None)
def main(cfg: DictConfig) -> None:
    print(evaluate(cfg))


if __name__ == "__main__":
    main()
