"""Scene cache: houses, their grids, graphs and per-goal distance fields.

Fields are computed once per (scene, goal category, storey, success rule) and reused by
every episode, env and metric that asks for them.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from torchnav.categories import CATEGORIES, GOAL_CATEGORIES
from torchnav.sim.geodesic import SUCCESS_RULES, GridGraph, distance_field, success_region
from torchnav.sim.house import house_from_scene_id
from torchnav.sim.occupancy import AgentBody, NavGrid, nav_grid
from torchnav.sim.scene import House


@dataclass(frozen=True)
class SceneData:
    """A house with its grids and walkable graph.

    Attributes:
        house: the generated house.
        grid: its navigation grids (:func:`~torchnav.sim.occupancy.nav_grid`).
        graph: the graph of its navigable cells, both storeys in one.

    Examples:
        >>> data = SceneStore().scene("tn2-s000003-f1-A")
        >>> data.house.seed, data.grid.navigable.shape == data.graph.node.shape
        (3, True)
    """

    house: House
    grid: NavGrid
    graph: GridGraph


def _check_rule(rule: str) -> str:
    if rule not in SUCCESS_RULES:
        raise ValueError(f"success_rule={rule!r} is unknown; allowed: {list(SUCCESS_RULES)}")
    return rule


class SceneStore:
    """LRU cache of :class:`SceneData` and goal distance fields.

    Args:
        body: the agent's collision cylinder the grids are made for.
        success_rule: ``"geodesic"``, ``"semexp_circle"`` or ``"habitat"`` (see
            :mod:`torchnav.sim.geodesic`): the rule of :meth:`goal_field`'s default.
        success_distance: metres from a goal object within which stopping succeeds.
        max_scenes: scenes kept before the least recently used is dropped.
        max_fields: goal distance fields kept before the least recently used is dropped.

    Examples:
        >>> store = SceneStore()
        >>> field = store.goal_field("tn2-s000003-f1-A", goal=4, storey=0)  # toilet
        >>> field.shape[0], float(field.min())
        (1, 0.0)
    """

    def __init__(self, body: AgentBody = AgentBody(), success_rule: str = "geodesic",
                 success_distance: float = 1.0, max_scenes: int = 64, max_fields: int = 256):
        _check_rule(success_rule)
        self.body, self.success_rule, self.success_distance = body, success_rule, success_distance
        self._scenes: OrderedDict[str, SceneData] = OrderedDict()
        self._fields: OrderedDict[tuple, np.ndarray] = OrderedDict()
        self.max_scenes, self.max_fields = max_scenes, max_fields

    def scene(self, scene_id: str) -> SceneData:
        """Return (and cache) the house, grid and graph of a scene id."""
        if scene_id in self._scenes:
            self._scenes.move_to_end(scene_id)
            return self._scenes[scene_id]
        house = house_from_scene_id(scene_id)
        grid = nav_grid(house, self.body)
        data = SceneData(house, grid, GridGraph(grid.navigable, grid.height, grid.resolution,
                                                self.body.max_climb))
        self._scenes[scene_id] = data
        if len(self._scenes) > self.max_scenes:
            self._scenes.popitem(last=False)
        return data

    def goal_field(self, scene_id: str, goal: int, storey: int,
                   rule: str | None = None) -> np.ndarray:
        """Return (S, Gy, Gx) geodesic metres to the goal's success region (0 inside)
        under ``rule`` (default: the store's ``success_rule``)."""
        if not 0 <= goal < len(GOAL_CATEGORIES):
            raise ValueError(f"goal={goal} must index categories.GOAL_CATEGORIES (0..5)")
        rule = self.success_rule if rule is None else _check_rule(rule)
        key = (scene_id, goal, storey, rule)
        if key in self._fields:
            self._fields.move_to_end(key)
            return self._fields[key]
        data = self.scene(scene_id)
        if not 0 <= storey < data.house.num_storeys:
            raise ValueError(f"floor_id={storey} is out of range for {scene_id} "
                             f"({data.house.num_storeys} storeys)")
        category = GOAL_CATEGORIES[goal]
        if category not in data.house.categories_on_storey(storey):
            raise ValueError(f"object_category={CATEGORIES[category]!r} is absent from storey "
                             f"{storey} of {scene_id}")
        region = success_region(data.house, data.grid, category, storey, rule,
                                self.success_distance)
        field = distance_field(data.graph, region)
        self._fields[key] = field
        if len(self._fields) > self.max_fields:
            self._fields.popitem(last=False)
        return field
