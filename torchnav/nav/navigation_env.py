"""Factories for the navigation chain and the heuristic goal policies.

``navigation_env`` composes the whole low-level loop and the macro step, in the order
of DESIGN.md section 2 (each stage a TorchRL transform, each enhancement optional):

    MacroStep(ObjectNavEnv -> RenderRGBD -> Detect -> SemanticMap -> [RemappingMask]
              -> TraceRecorder -> [UntrapHelper] -> LocalPlanner -> [DynamicGoalSelection])
      -> GoalToWorld

Inverse transforms run right to left, so a step turns the policy's ``goal`` into
``goal_world``, repeats the inner loop (goal selection, planner, untrap, env, render,
map) up to ``macro_steps`` times, and returns the last observation.

>>> env = navigation_env("val_mini", num_envs=2, macro_steps=3)
>>> td = env.reset()
>>> td = env.step(goal_policy("frontier")(td))
>>> td["next", "macro_steps"].tolist()
[3, 3]
"""

from __future__ import annotations

from collections.abc import Sequence

from torchrl.envs import Compose, Transform, TransformedEnv

from torchnav.enhance.dynamic_goal import DynamicGoalSelection
from torchnav.enhance.remapping_mask import RemappingMask
from torchnav.enhance.untrap_helper import UntrapHelper
from torchnav.eval.trace_recorder import TraceRecorder
from torchnav.nav.corner_goal import CornerGoal
from torchnav.nav.frontier_goal import FrontierGoal
from torchnav.nav.goal_to_world import GoalToWorld
from torchnav.nav.local_planner import LocalPlanner
from torchnav.nav.macro_step import MacroStep
from torchnav.nav.random_goal import RandomGoal
from torchnav.nav.unexplored_corner_goal import UnexploredCornerGoal
from torchnav.perception.detect import Detect
from torchnav.perception.semantic_map import SemanticMap
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.render_rgbd import RenderRGBD
from torchnav.sim.scene_store import SceneStore
from torchnav.viz.episode_video import EpisodeVideo

POLICIES = ("frontier", "frontier_nearest", "frontier_farthest", "corner", "corner_unexplored",
            "random")


def goal_policy(name: str, map_size: int = 240, seed: int = 0):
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


def navigation_env(split: str = "val_mini", num_envs: int = 1, map_size: int = 240,
                   detector: str = "gt", detector_options: dict | None = None,
                   augment: bool = False, untrap: bool = True, dynamic_goal: bool = True,
                   remapping: bool = True, macro_steps: int = 25, replan: str = "lazy",
                   compile: bool = False, max_steps: int = 500, seed: int = 0,
                   video: bool = False, height_map: bool = False,
                   num_scenes: int | None = None, top: Sequence[Transform] = (),
                   store: SceneStore | None = None) -> TransformedEnv:
    """Return the full navigation env (high-level action ``goal``); see the module doc.

    ``video=True`` adds an :class:`EpisodeVideo` of env 0's first episode;
    ``height_map=True`` makes the map keep heights; ``num_scenes`` restricts a sampled
    split to its first houses; ``top`` transforms run after ``GoalToWorld``, once per
    high-level step (one Compose: each appended transform would rebuild the specs)."""
    source = EpisodeSource(split, store or SceneStore(), seed, num_scenes=num_scenes)
    base = ObjectNavEnv(num_envs=num_envs, max_steps=max_steps, seed=seed, source=source)
    stages = [RenderRGBD(compile=compile), Detect(detector, **(detector_options or {})),
              SemanticMap(map_size, augment=augment, height_map=height_map)]
    stages += [RemappingMask()] if remapping else []
    stages += [TraceRecorder()]
    stages += [UntrapHelper()] if untrap else []
    planner = LocalPlanner(replan=replan)
    stages += [planner] + ([EpisodeVideo(planner)] if video else [])
    stages += [DynamicGoalSelection()] if dynamic_goal else []
    low = TransformedEnv(base, Compose(*stages))
    return TransformedEnv(MacroStep(low, macro_steps), Compose(GoalToWorld(map_size), *top))
