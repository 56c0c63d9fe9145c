"""``evaluate``: run (or resume) one evaluation that a config describes; the library's
entry point for recipes, benchmarks, tests and studies.

The config is ``conf/evaluate/``'s (groups ``detector``, ``mapping``, ``policy``,
``enhance``, ``eval``; fields ``seed``, ``out_dir``, ``progress``, ``threads``), checked
by :func:`~torchnav.recipe_config.check_config` before anything is written. The
chain comes from :mod:`torchnav.chains`; a heuristic policy (``policy=frontier`` ...)
or a trained one (``policy=rl policy.checkpoint=...``) names the long-term goals.
Results go to ``out_dir``: ``episodes.jsonl`` (one record per episode), the summary
files of :func:`~torchnav.eval.summary.write_summary`, and ``episode.mp4`` with
``eval.video``. A killed run started again with the same configuration continues
where it stopped and ends with the same table; another configuration in the same
``out_dir`` is refused.

>>> import tempfile
>>> from torchnav.recipe_config import compose_config
>>> cfg = compose_config("evaluate", ["eval.num_episodes=2", "eval.num_envs=2", "threads=1",
...                      "eval.macro_steps=5", "eval.max_steps=10", "progress=false",
...                      f"out_dir={tempfile.mkdtemp()}"])
>>> result = evaluate(cfg)
>>> result.summary["episodes"], len(result.records), sorted(result.records[0])[:3]
(2, 2, ['category', 'd_dts', 'd_spl'])
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf

from torchnav.chains import (
    device_entry,
    goal_policy,
    navigation_env,
    navigation_options,
    policy_env,
    torch_device,
)
from torchnav.env_layers import transforms_of
from torchnav.eval.input_files import input_file_digests
from torchnav.eval.metrics import spl_extra
from torchnav.eval.results_store import ResultsStore
from torchnav.eval.runner import iter_episodes, objectnav_env
from torchnav.eval.summary import write_summary
from torchnav.policy.actor_critic import ActorCritic
from torchnav.policy.checkpoint import load_actor_critic, seed_all
from torchnav.recipe_config import check_config
from torchnav.sim.house import GENERATOR_VERSION
from torchnav.sim.scene_store import SceneStore
from torchnav.viz.episode_video import EpisodeVideo

VOLATILE = ("progress", "threads", "experiment")  # how a run is watched (and a null guard)


@dataclass(frozen=True)
class EvaluationResult:
    """What an evaluation run wrote.

    Args:
        out_dir: the run's directory.
        summary: the metrics (SR, SPL, DTS, D-SR, D-SPL, D-DTS, their ``_ci`` and
            ``_ci_house`` half-widths, ``episodes``, ``name``) over every recorded episode.
        records: the per-episode records of the episodes asked for (indices below
            ``eval.num_episodes``), by episode index.
        failures: episode outcome counts.
        report: the printed table, outcomes and timing.

    Examples:
        ``evaluate`` builds one from its ``ResultsStore`` and ``write_summary``; by hand:

        >>> import tempfile, torch
        >>> from torchnav.eval.results_store import ResultsStore
        >>> from torchnav.eval.runner import EpisodeRecord
        >>> from torchnav.eval.summary import write_summary
        >>> store = ResultsStore(tempfile.mkdtemp(), {"policy": "by hand"})
        >>> for i, end in enumerate([0.0, 0.25]):  # reached, stopped 0.25 m short
        ...     store.append(EpisodeRecord(i, str(i), "tn2-s000003-f1-A", "chair", 0.5, end == 0,
        ...                                torch.tensor([0.5, 0.25, end]),
        ...                                torch.tensor([0.0, 0.25, 0.5]), stopped=True).as_row())
        >>> summary, failures, table = write_summary(store, "by hand")
        >>> result = EvaluationResult(store.dir, summary, list(store.records.values()),
        ...                           failures, table)
        >>> result.summary["episodes"], result.summary["SR"], result.failures
        (2, 0.5, {'success': 1, 'wrong_object': 1})
        >>> (result.out_dir / "summary.json").exists(), result.records[1]["failure"]
        (True, 'wrong_object')
    """

    out_dir: Path
    summary: dict
    records: list[dict]
    failures: dict[str, int]
    report: str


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


def evaluate(cfg: DictConfig, store: SceneStore | None = None) -> EvaluationResult:
    """Run (or resume) the evaluation ``cfg`` describes; see the module doc.

    Args:
        cfg: the evaluation config.
        store: a scene cache shared between runs of one process.
    """
    check_config(cfg, "evaluate")
    e = cfg.eval
    extra = spl_extra(e.spl_distance)
    if store is None:
        store = SceneStore(success_rule=e.success_rule)
    elif store.success_rule != e.success_rule:
        raise ValueError(f"eval.success_rule={e.success_rule!r}, but the scene cache passed "
                         f"uses {store.success_rule!r}")
    torch.set_num_threads(cfg.threads)
    seed_all(cfg.seed)
    run_cfg = OmegaConf.to_container(cfg, resolve=True)
    for k in VOLATILE:
        run_cfg.pop(k)
    run_cfg["eval"].pop("num_episodes")  # a run may be extended
    run_cfg["benchmark_version"] = GENERATOR_VERSION
    digests = input_file_digests(run_cfg)
    if digests:  # a path may later hold another file: resume only with the same one
        run_cfg["input_files"] = digests
    device = torch_device(cfg.device)
    device_entry(run_cfg, device)
    options = navigation_options(cfg, e.split, e.num_envs, e.macro_steps, e.max_steps,
                                 replan=e.replan, compile=e.compile, video=e.video)
    if cfg.policy.name == "rl":
        ac = rl_policy(cfg).to(device)
        env = policy_env(ac.spec, options, store=store)
        policy = functools.partial(ac.act, sample=cfg.policy.sample)
    else:
        env = navigation_env(options, store=store)
        policy = goal_policy(cfg.policy.name, cfg.mapping.map_size, cfg.seed)
    source = objectnav_env(env).source
    total = len(source) if e.num_episodes is None else int(e.num_episodes)
    if not 0 < total <= len(source):
        raise ValueError(f"eval.num_episodes={e.num_episodes}: must be in 1..{len(source)}")
    results = ResultsStore(Path(cfg.out_dir), run_cfg)  # written once the run is checked
    wanted = set(source.order[:total])  # the first `total` handed out: every house
    source.skip = (results.done & wanted) | (set(range(len(source))) - wanted)
    todo = total - len(results.done & wanted)
    if results.done:
        print(f"resuming {results.dir}: {total - todo} of {total} episodes already done")
    t0, steps = time.perf_counter(), 0
    if todo:
        for rec in iter_episodes(env, policy, todo, progress=cfg.progress):
            results.append(rec.as_row(extra))
            steps += rec.num_steps
    wall = time.perf_counter() - t0
    name = f"{cfg.policy.name} / {cfg.detector.name} / {cfg.mapping.name} / {cfg.enhance.name}"
    # the episodes asked for: a shorter rerun of a longer run summarises its own episodes
    summary, failures, table = write_summary(results, f"{name} / {e.split}", wanted)
    outcomes = ", ".join(f"{k} {v}" for k, v in failures.items())
    report = f"{table}\n\nepisode outcomes: {outcomes}"
    videos = transforms_of(env, EpisodeVideo)
    if videos and videos[0].frames:
        written = videos[0].write(results.dir / "episode.mp4")
        report += f"\nvideo of the first episode run: {written}"
    if todo:
        report += (f"\n\n{todo} episodes, {steps} low-level steps in {wall:.0f} s "
                   f"({steps / wall:.0f} steps/s, B={e.num_envs})")
    report += f"\nwrote {results.dir}/summary.md, summary.csv, summary.json, episodes.jsonl"
    records = [results.records[i] for i in sorted(results.records) if i in wanted]
    return EvaluationResult(results.dir, summary, records, failures, report)
