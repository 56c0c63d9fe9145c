"""The one place that builds chains: navigation env, policy env, heuristic goal policies.

Every env the recipes, the trainer, the benchmarks and the tests run comes from here,
assembled one transform per line in pipeline order (the README's pipeline), from a
:class:`NavigationOptions` (what each stage is) and, for a learned policy, its
:class:`~torchnav.policy.actor_critic.PolicySpec`::

    MacroStep(ObjectNavEnv -> RenderRGBD -> Detect -> [RemappingMask] -> SemanticMap
              -> TraceRecorder -> [UntrapHelper] -> LocalPlanner -> [EpisodeVideo]
              -> [DynamicGoalSelection])
      -> GoalToWorld -> (policy env: ObjectNavReward -> MapObservation
                         -> [FrontierCandidates] -> [CandidateGoal])

Inverse transforms run right to left, so a step turns the policy's ``goal`` (or
``goal_index``) into ``goal_world``, repeats the inner loop (goal selection, planner,
untrap, env, render, detect, map) up to ``macro_steps`` times, and returns the last
observation. Stages talk only through tensordict keys (``torchnav.keys``).

>>> env = navigation_env(NavigationOptions("val_mini", num_envs=2, macro_steps=3))
>>> td = env.reset()
>>> td = env.step(goal_policy("frontier")(td))
>>> td["next", "macro_steps"].tolist()
[3, 3]
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import Compose, ExcludeTransform, Transform, TransformedEnv

from torchnav import keys
from torchnav.enhance.dynamic_goal import DynamicGoalSelection
from torchnav.enhance.remapping_mask import RemappingMask
from torchnav.enhance.untrap_helper import UntrapHelper
from torchnav.eval.trace_recorder import TraceRecorder
from torchnav.nav.candidate_goal import CandidateGoal
from torchnav.nav.corner_goal import CornerGoal
from torchnav.nav.frontier_goal import FrontierGoal
from torchnav.nav.goal_to_world import GoalToWorld
from torchnav.nav.local_planner import REPLAN, LocalPlanner
from torchnav.nav.macro_step import MacroStep
from torchnav.nav.random_goal import RandomGoal
from torchnav.nav.unexplored_corner_goal import UnexploredCornerGoal
from torchnav.perception.detect import Detect, backend_class
from torchnav.perception.map_observation import MapObservation
from torchnav.perception.semantic_map import SemanticMap
from torchnav.policy.actor_critic import PolicySpec
from torchnav.policy.frontier_candidates import FrontierCandidates
from torchnav.rewards import ObjectNavReward
from torchnav.row_reset_env import RowResetEnv
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.render_rgbd import RenderRGBD
from torchnav.sim.scene_store import SceneStore
from torchnav.viz.episode_video import EpisodeVideo

HEAVY_KEYS = (keys.RGB, keys.DEPTH, keys.SEMANTIC, keys.SEMANTIC_GT, keys.INSTANCE_GT,
              keys.LOCAL_MAP, keys.GLOBAL_MAP)  # what no policy reads: frames, raw maps
DEVICES = ("auto", "cpu", "cuda")  # auto: cuda when torch sees one, else cpu
POLICIES = ("frontier", "frontier_nearest", "frontier_farthest", "corner", "corner_unexplored",
            "random")


def torch_device(device: str) -> torch.device:
    """Return the torch device a ``device`` option (one of :data:`DEVICES`) names.

    ``auto`` is ``cuda`` when torch sees a GPU, else ``cpu``; ``cuda`` without one is
    refused with a ``ValueError`` naming the option.

    >>> torch_device("cpu")
    device(type='cpu')
    >>> torch_device("tpu")
    Traceback (most recent call last):
    ...
    ValueError: device='tpu'; allowed: ['auto', 'cpu', 'cuda']
    """
    if device not in DEVICES:
        raise ValueError(f"device={device!r}; allowed: {list(DEVICES)}")
    if device == "auto":
        device = "cuda" if torch.cuda.is_available() else "cpu"
    if device == "cuda" and not torch.cuda.is_available():
        raise ValueError("device='cuda' but this torch sees no CUDA GPU "
                         f"(torch {torch.__version__}, built for CUDA "
                         f"{torch.version.cuda or 'none'}); use device=cpu or device=auto")
    return torch.device(device)


def device_entry(run_cfg: dict, device: torch.device) -> dict:
    """Set a stored run config's ``device`` to the device type it runs on, leaving it out
    on the CPU (today's runs, stored without one, stay resumable); return ``run_cfg``.

    >>> cpu, gpu = torch.device("cpu"), torch.device("cuda")
    >>> device_entry({"device": "auto"}, cpu), device_entry({"device": "auto"}, gpu)
    ({}, {'device': 'cuda'})
    """
    run_cfg.pop("device", None)
    if device.type != "cpu":
        run_cfg["device"] = device.type
    return run_cfg


@dataclass(frozen=True)
class NavigationOptions:
    """What the navigation chain is made of: the episodes, each stage, the strategies.

    Args:
        split: the episode split (``val_mini``, ``val``, ``multifloor_val``, ``train``).
        num_envs: envs stepped as one batch.
        map_size: M, the local map's side in cells (5 cm each): 240 or 480 in the study.
        detector: the ``Detect`` backend (``gt``, ``noisy``, ``learned``, ``maskrcnn``,
            ``yolo``, ``rfdetr``).
        detector_options: keyword arguments of that backend.
        augment: switch on the map augmentation (``MapAugment`` defaults).
        height_map: the map also keeps heights (the study's height-map ablation).
        untrap: the untrap helper (test-time strategy).
        dynamic_goal: dynamic goal selection (test-time strategy).
        remapping: the remapping mask (test-time strategy).
        macro_steps: low-level steps per high-level (goal) step.
        max_steps: episode step limit.
        replan: the planner's replanning rule (``lazy`` or ``always``).
        compile: ``torch.compile`` the renderer.
        seed: seed of the env, its episode sampling and its noise.
        video: record env 0's first episode (an ``EpisodeVideo`` after the planner).
        num_scenes: restrict a sampled split to its first houses (None: all).
        device: where the simulator, renderer, detector, map and planner run (one of
            :data:`DEVICES`; the planner solves its fields on the device too).

    Examples:
        >>> from torchnav.env_layers import transforms_of
        >>> opts = NavigationOptions("val_mini", num_envs=2, macro_steps=3, untrap=False)
        >>> opts.map_size, opts.detector, opts.dynamic_goal
        (240, 'gt', True)
        >>> env = navigation_env(opts)  # the chain leaves out the switched-off stages
        >>> len(transforms_of(env, UntrapHelper)), len(transforms_of(env, DynamicGoalSelection))
        (0, 1)
        >>> env.batch_size
        torch.Size([2])
        >>> NavigationOptions(macro_steps=0)
        Traceback (most recent call last):
        ...
        ValueError: macro_steps=0 must be a positive int
        >>> NavigationOptions(replan="never")
        Traceback (most recent call last):
        ...
        ValueError: replan='never'; allowed: ['lazy', 'always']
    """

    split: str = "val_mini"
    num_envs: int = 1
    map_size: int = 240
    detector: str = "gt"
    detector_options: Mapping = field(default_factory=dict)
    augment: bool = False
    height_map: bool = False
    untrap: bool = True
    dynamic_goal: bool = True
    remapping: bool = True
    macro_steps: int = 25
    max_steps: int = 500
    replan: str = "lazy"
    compile: bool = False
    seed: int = 0
    video: bool = False
    num_scenes: int | None = None
    device: str = "cpu"

    def __post_init__(self) -> None:
        for name in ("num_envs", "macro_steps", "max_steps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}={value!r} must be a positive int")
        if self.replan not in REPLAN:
            raise ValueError(f"replan={self.replan!r}; allowed: {list(REPLAN)}")
        if self.device not in DEVICES:
            raise ValueError(f"device={self.device!r}; allowed: {list(DEVICES)}")


def reads_rgb(options: NavigationOptions) -> bool:
    """Return whether a stage of the chain reads the colour image: the detector (ground
    truth and the noisy model read labels) or the video. Without a reader the renderer
    renders no colour (the same depth and labels, faster).

    >>> reads_rgb(NavigationOptions(detector="gt")), reads_rgb(NavigationOptions(video=True))
    (False, True)
    """
    return keys.RGB in backend_class(options.detector).in_keys or options.video


def navigation_env(options: NavigationOptions, top: Sequence[Transform] = (),
                   store: SceneStore | None = None) -> TransformedEnv:
    """Return the navigation env (high-level action ``goal``); see the module doc.

    Args:
        options: the chain's stages.
        top: transforms run after ``GoalToWorld``, once per high-level step (one
            Compose: each appended transform would rebuild the specs).
        store: a scene cache shared between envs of one process.
    """
    o = options
    device = torch_device(o.device)
    source = EpisodeSource(o.split, store or SceneStore(), o.seed, num_scenes=o.num_scenes)
    base = ObjectNavEnv(num_envs=o.num_envs, max_steps=o.max_steps, seed=o.seed, source=source,
                        device=device)
    stages = [
        RenderRGBD(compile=o.compile, rgb=reads_rgb(o)),
        Detect(o.detector, **o.detector_options),
        RemappingMask() if o.remapping else None,
        SemanticMap(o.map_size, augment=o.augment, height_map=o.height_map),
        TraceRecorder(o.max_steps),
        UntrapHelper() if o.untrap else None,
        LocalPlanner(replan=o.replan, expose_plan=o.video),
        EpisodeVideo() if o.video else None,
        DynamicGoalSelection() if o.dynamic_goal else None,
    ]
    # .to: a learned detector's weights go where the frames are
    low = RowResetEnv(base, Compose(*[t for t in stages if t is not None]).to(device))
    return RowResetEnv(MacroStep(low, o.macro_steps),
                          Compose(GoalToWorld(o.map_size), *top).to(device))


def policy_env(spec: PolicySpec, options: NavigationOptions, reward: str = "type1",
               reward_options: Mapping | None = None, store: SceneStore | None = None,
               slim: bool = False) -> TransformedEnv:
    """Return the navigation env as the learned policy ``spec`` sees it.

    On top of :func:`navigation_env` it adds, once per high-level step, the reward, the
    policy's map encoding, the frontier slots of the frontier action space and the
    candidate lookup of the discrete ones, so the env's action is the actor's output
    (``goal`` or ``goal_index``). The map size and height map follow ``spec``. With
    ``slim``, the camera frames and raw maps (:data:`HEAVY_KEYS`) are dropped from what
    the env returns, so a collector stores only what the policy, the loss and the
    episode statistics read (``MacroStep`` keeps the inner loop's own copy).

    Examples:
        >>> env = policy_env(PolicySpec(action="discrete"),
        ...                  NavigationOptions("val_mini", num_envs=2, macro_steps=2))
        >>> list(env.action_keys), env.reset()["map_rgb"].shape
        (['goal_index'], torch.Size([2, 3, 240, 240]))
        >>> slim = policy_env(PolicySpec(), NavigationOptions("val_mini", macro_steps=2),
        ...                   slim=True)
        >>> "local_map" in slim.reset().keys(), "map_rgb" in slim.reset().keys()
        (False, True)
    """
    top = [
        ObjectNavReward(reward, **(reward_options or {})),
        MapObservation(spec.obs),
        FrontierCandidates(spec.num_frontiers, spec.map_size)
        if spec.action == "frontier" else None,
        CandidateGoal(spec.candidates if spec.action == "discrete" else spec.num_frontiers)
        if spec.action != "continuous" else None,
        ExcludeTransform(*(k for k in HEAVY_KEYS if k != keys.RGB or reads_rgb(options)))
        if slim else None,
    ]
    options = dataclasses.replace(options, map_size=spec.map_size,
                                  height_map=spec.obs == "height")
    return navigation_env(options, [t for t in top if t is not None], store)


def goal_policy(name: str, map_size: int = 240, seed: int = 0) -> TensorDictModuleBase:
    """Return the heuristic long-term-goal policy ``name`` (one of :data:`POLICIES`)."""
    if name not in POLICIES:
        raise ValueError(f"policy={name!r}; allowed: {list(POLICIES)}")
    if name.startswith("frontier"):
        return FrontierGoal(selection=name.partition("_")[2] or "default", map_size=map_size)
    if name == "corner":
        return CornerGoal(map_size=map_size, seed=seed)
    if name == "corner_unexplored":
        return UnexploredCornerGoal()
    return RandomGoal(seed=seed)


def policy_spec(cfg: DictConfig) -> PolicySpec:
    """Return the network :class:`PolicySpec` a training / evaluation config names.

    Examples:
        >>> cfg = OmegaConf.create({"obs": {"name": "standard"}, "action": {
        ...     "name": "discrete", "candidates": [[0.1, 0.1], [0.9, 0.9]]},
        ...     "network": {"name": "semexp", "pool": 1}, "mapping": {"map_size": 240}})
        >>> spec = policy_spec(cfg)
        >>> spec.action, spec.num_choices, spec.candidates[1]
        ('discrete', 2, (0.9, 0.9))
    """
    net, act = cfg.network, cfg.action
    vit = {k: net[k] for k in ("patches_per_side", "vit_layers", "vit_heads", "vit_width",
                               "vit_mlp") if k in net}
    extra = {"candidates": act.candidates} if "candidates" in act else {}
    return PolicySpec(obs=cfg.obs.name, action=act.name,
                      goal_distribution=act.get("goal_distribution", "beta"), network=net.name,
                      map_size=cfg.mapping.map_size, pool=net.pool,
                      num_frontiers=act.get("num_frontiers", 8), **extra, **vit)


def navigation_options(cfg: DictConfig, split: str, num_envs: int, macro_steps: int,
                       max_steps: int, enhance: DictConfig | None = None,
                       **overrides) -> NavigationOptions:
    """Return the :class:`NavigationOptions` of a hydra config's stage groups.

    Args:
        cfg: a config with ``detector``, ``mapping``, ``enhance`` groups and ``seed``.
        split: the episode split.
        num_envs: envs per batch.
        macro_steps: low-level steps per goal step.
        max_steps: episode step limit.
        enhance: the test-time strategies' flags (``untrap``, ``dynamic_goal``,
            ``remapping``); default ``cfg.enhance``.
        overrides: further :class:`NavigationOptions` fields (``replan``, ``compile``,
            ``video``, ``num_scenes``); ``device`` defaults to ``cfg.device`` (``cpu``
            where the config has none).
    """
    e = cfg.enhance if enhance is None else enhance
    overrides.setdefault("device", cfg.get("device", "cpu"))
    return NavigationOptions(
        split=split, num_envs=num_envs, map_size=cfg.mapping.map_size,
        detector=cfg.detector.name,
        detector_options=OmegaConf.to_container(cfg.detector.options),
        augment=cfg.mapping.augment, untrap=e.untrap, dynamic_goal=e.dynamic_goal,
        remapping=e.remapping, macro_steps=macro_steps, max_steps=max_steps, seed=cfg.seed,
        **overrides)
