"""The recipes' hydra configs: where they live, composing them from Python, checking them
before a run writes anything.

Each recipe has its own tree, so its ``--help`` lists only its groups: ``conf/evaluate/``
(``recipes/evaluate.py``: ``policy``, ``eval``) and ``conf/train_ppo/``
(``recipes/train_ppo.py``: ``obs``, ``action``, ``network``, ``reward``, ``train``,
``experiment``). The stage groups both use (``detector``, ``mapping``, ``enhance``) live
in ``conf/stages/``, which each tree's primary config adds to its search path through the
``torchnav_conf`` resolver registered here (importing ``torchnav`` registers it).

:func:`check_config` names a bad field with its allowed values (and the nearest one)
before anything is written; sweeps (``--multirun``) go under ``outputs/multirun/``.

>>> cfg = compose_config("evaluate", ["policy=corner", "eval.num_envs=2"])
>>> cfg.policy.name, cfg.detector.name, "obs" in cfg
('corner', 'gt', False)
>>> check_config(compose_config("evaluate", ["eval.num_episodes=two"]), "evaluate")
Traceback (most recent call last):
...
ValueError: eval.num_episodes='two' must be an int >= 1 or null
"""

from __future__ import annotations

import difflib
import os
import warnings
from collections.abc import Sequence
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, OmegaConf

from torchnav.chains import DEVICES, POLICIES, torch_device
from torchnav.eval.metrics import SPL_DISTANCES
from torchnav.nav.local_planner import REPLAN
from torchnav.perception.detect import BACKENDS
from torchnav.policy.actor_critic import ACTIONS, GOAL_DISTRIBUTIONS, OBSERVATIONS
from torchnav.policy.backbones import NETWORKS
from torchnav.rewards import REWARD_TYPES
from torchnav.sim.episodes import SPLITS, is_split_file, split_name
from torchnav.sim.geodesic import SUCCESS_RULES

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"
RECIPES = ("evaluate", "train_ppo")
LOGGERS = ("csv", "tensorboard")
COLLECTORS = ("local", "ray")  # train.collector: this machine's processes, or Ray actors
HELD_OUT = ("test",)  # splits that training never sees (it may not even report on them)



def config_groups(folder: str) -> str:
    """Return ``group: option, ...`` lines of the config groups in ``conf/<folder>``.

    >>> config_groups("stages").splitlines()[0]
    'detector: gt, learned, maskrcnn, noisy, noisy_like_learned_a, noisy_like_learned_b, yolo'
    """
    return "\n".join(f"{g.name}: " + ", ".join(sorted(p.stem for p in g.glob("*.yaml")))
                     for g in sorted((CONF_DIR / folder).iterdir()) if g.is_dir())


OmegaConf.register_new_resolver("torchnav_conf", lambda sub="": str(CONF_DIR / sub),
                                replace=True)
OmegaConf.register_new_resolver("torchnav_groups", config_groups, replace=True)
OmegaConf.register_new_resolver("torchnav_split_name", split_name, replace=True)


def rules_suffix(success_rule: str, spl_distance: str) -> str:
    """Return the output-folder suffix of non-default success and SPL rules ("" for the
    defaults), so runs under other rules do not collide with the default's folder.

    >>> rules_suffix("geodesic", "region"), rules_suffix("habitat", "object")
    ('', '-habitat-spl_object')
    """
    rule = "" if success_rule == SUCCESS_RULES[0] else f"-{success_rule}"
    spl = "" if spl_distance == SPL_DISTANCES[0] else f"-spl_{spl_distance}"
    return rule + spl


OmegaConf.register_new_resolver("torchnav_rules", rules_suffix, replace=True)


def compose_config(recipe: str, overrides: Sequence[str] = (),
                   config_dirs: Sequence[str | Path] = ()) -> DictConfig:
    """Return recipe ``recipe``'s config (one of :data:`RECIPES`) with ``overrides``.

    Args:
        recipe: ``"evaluate"`` or ``"train_ppo"``.
        overrides: hydra overrides, as on the command line.
        config_dirs: further config folders searched for groups (as ``--config-dir``
            adds one, e.g. a study's ``conf/`` with its own experiments).
    """
    if recipe not in RECIPES:
        raise ValueError(f"recipe={recipe!r}; allowed: {list(RECIPES)}")
    extra = []
    if config_dirs:
        paths = [CONF_DIR / "stages", *map(Path, config_dirs)]
        extra = ["hydra.searchpath=[" + ",".join(f"file://{Path(p).resolve()}" for p in paths)
                 + "]"]
    with initialize_config_dir(str(CONF_DIR / recipe), version_base=None):
        return compose(recipe, overrides=[*overrides, *extra])


def _choice(name: str, value: object, allowed: Sequence[str]) -> None:
    if value not in allowed:
        near = difflib.get_close_matches(str(value), list(allowed), n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise ValueError(f"{name}={value!r}; allowed: {list(allowed)}{hint}")


def _int(name: str, value: object, low: int = 1, none_ok: bool = False) -> None:
    if value is None and none_ok:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ValueError(f"{name}={value!r} must be an int >= {low}"
                         + (" or null" if none_ok else ""))


def _flag(name: str, value: object) -> None:
    if not isinstance(value, bool):
        raise ValueError(f"{name}={value!r} must be true or false")


def _stages(cfg: DictConfig) -> None:
    _choice("detector.name", cfg.detector.name, list(BACKENDS))
    _int("mapping.map_size", cfg.mapping.map_size, 2)
    _flag("mapping.augment", cfg.mapping.augment)
    for k in ("untrap", "dynamic_goal", "remapping"):
        _flag(f"enhance.{k}", cfg.enhance[k])
    _int("seed", cfg.seed, 0)
    _int("threads", cfg.threads)
    _flag("progress", cfg.progress)
    _choice("device", cfg.get("device", "cpu"), DEVICES)
    torch_device(cfg.get("device", "cpu"))  # device=cuda on a machine without one


def check_config(cfg: DictConfig, recipe: str) -> None:
    """Raise ``ValueError`` naming the first bad field of a ``recipe`` config, with the
    allowed values; warn when ``threads`` oversubscribes a loaded machine."""
    _stages(cfg)
    if recipe == "evaluate":
        if cfg.get("experiment") is not None:
            raise ValueError(f"experiment={cfg.experiment!r} is a training row: run "
                             f"recipes/train_ppo.py experiment={cfg.experiment}, then evaluate "
                             "it with policy=rl policy.checkpoint=<its out_dir>/policy.pt")
        _choice("policy.name", cfg.policy.name, [*POLICIES, "rl"])
        e = cfg.eval
        if is_split_file(e.split):
            if not Path(e.split).is_file():
                raise ValueError(f"eval.split={e.split!r}: no such episode file")
        else:
            _choice("eval.split", e.split, [*SPLITS, "<a path to an episode file *.json.gz>"])
        _int("eval.num_episodes", e.num_episodes, none_ok=True)
        for k in ("num_envs", "macro_steps", "max_steps"):
            _int(f"eval.{k}", e[k])
        _choice("eval.replan", e.replan, REPLAN)
        _choice("eval.success_rule", e.success_rule, SUCCESS_RULES)
        _choice("eval.spl_distance", e.spl_distance, SPL_DISTANCES)
        _flag("eval.compile", e.compile)
        _flag("eval.video", e.video)
    elif recipe == "train_ppo":
        _choice("obs.name", cfg.obs.name, list(OBSERVATIONS))
        _choice("action.name", cfg.action.name, ACTIONS)
        _choice("action.goal_distribution", cfg.action.get("goal_distribution", "beta"),
                GOAL_DISTRIBUTIONS)
        _choice("network.name", cfg.network.name, NETWORKS)
        _choice("reward.kind", cfg.reward.kind, REWARD_TYPES)
        _choice("logger", cfg.logger, LOGGERS)
        t = cfg.train
        development = [s for s in SPLITS if s not in HELD_OUT]
        _choice("train.split", t.split, development)
        _choice("train.eval_split", t.eval_split, development)
        for k in ("num_envs", "workers", "horizon", "macro_steps", "max_steps",
                  "total_frames", "eval_episodes", "eval_num_envs", "checkpoint_every"):
            _int(f"train.{k}", t[k])
        _int("train.eval_every", t.eval_every, 0)
        _int("train.num_scenes", t.num_scenes, none_ok=True)
        _choice("train.collector", t.collector, COLLECTORS)
        if t.ray_address is not None and not isinstance(t.ray_address, str):
            raise ValueError(f"train.ray_address={t.ray_address!r} must be null, auto or "
                             "host:port")
        if t.num_envs % t.workers:
            raise ValueError(f"train.num_envs={t.num_envs} must be a multiple of "
                             f"train.workers={t.workers}")
    else:
        raise ValueError(f"recipe={recipe!r}; allowed: {list(RECIPES)}")
    _warn_if_oversubscribed(cfg.threads)


def _warn_if_oversubscribed(threads: int) -> None:
    cores = os.cpu_count() or 1
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else 0.0
    if load + threads > cores + 0.5 and threads > 1:
        warnings.warn(f"threads={threads} on {cores} cores with a load of {load:.1f}: "
                      "oversubscribed torch threads can run many times slower; use "
                      "threads=1 when other jobs share the cores", stacklevel=3)
