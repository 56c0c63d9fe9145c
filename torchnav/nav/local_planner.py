"""``LocalPlanner``: long-term goal + semantic map -> low-level action (SemExp's planner).

An inverse transform: before every low-level step it turns the goal held in
``goal_world`` into one of the four actions. Per step and env (all batched):

- traversable cells: the obstacle channel dilated by ``obstacle_dilation`` (a disk of
  15 cm), minus the collision map, plus visited cells and the agent's 3 x 3 cells;
  unexplored space counts as free;
- goal cells: the goal category's map cells dilated by ``goal_dilation`` (50 cm) once
  the category is in the map, otherwise the long-term goal's cell;
- a distance field from the goal cells (:func:`distance_fields`), the short-term goal
  = the cell of least distance within ``stg_radius`` (25 cm) of the agent, then turn
  towards it if the heading error exceeds ``turn_threshold_deg`` (15) or else forward;
- stop once the goal category is mapped and the agent is within ``stop_distance``
  (25 cm) of its goal cells.

A forward step that moved less than ``collision_threshold`` (0.20 m) marks cells ahead
of the agent in the collision map (SemExp's widening box). Replanning every step is
the hot spot of the whole system, so with ``replan="lazy"`` the field is reused until
it may be wrong for the agent: the goal cells or the map window changed, or a cell
whose traversability changed could lie on a shortest path from the agent (its
Euclidean distance to the agent plus its field value, minus the slack, is below the
agent's field value). Blocking a cell off every shortest path leaves the agent's
distance and best short-term goal unchanged, so the lazy planner takes the same
steps as ``replan="always"`` up to the slack; ``tests/test_local_planner.py`` checks
the path lengths agree within 5%. Each search also stops a little beyond the agent
(``horizon_factor`` x its straight-line distance to the goal + ``horizon_margin``):
cells farther from the goal than the agent cannot change its next step.

Writes ``action`` (inverse) and, after the step, ``goal_distance``: the planned map
distance (m) from the agent to its goal cells (inf if unreachable).
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from torchrl.data import Binary, Composite, Unbounded

from torchnav import keys
from torchnav.byte_kernels import rows_differ, rows_where, true_cells
from torchnav.categories import GOAL_CATEGORIES
from torchnav.map_channels import OBSTACLE, PAST, category_channel, env_planes
from torchnav.nav.dilation import disk_dilation
from torchnav.nav.grid_distance import SOLVERS, distance_fields
from torchnav.reset_mask import reset_mask
from torchnav.sim.env import FORWARD, LEFT, RIGHT, STOP
from torchnav.stateful import StatefulTransform

REPLAN = ("lazy", "always")
_STATE = ("field", "goal_cells", "category_cells", "category_goal", "planned_traversable",
          "collision_map", "field_origin", "last_pose", "last_action", "collision_width",
          "goal_distance", "search_limit")


def heading_action(delta: torch.Tensor, yaw: torch.Tensor, threshold: float) -> torch.Tensor:
    """Return LEFT/RIGHT/FORWARD (B,) for heading towards world offsets ``delta`` (B, 2)."""
    err = torch.atan2(delta[:, 1], delta[:, 0]) - yaw
    err = torch.atan2(torch.sin(err), torch.cos(err))
    return torch.where(err > threshold, LEFT, torch.where(err < -threshold, RIGHT, FORWARD))


class LocalPlanner(StatefulTransform):
    """Batched SemExp-style local planner with lazy exact replanning; see the module doc.

    Args:
        resolution: metres per map cell.
        obstacle_dilation: radius (m) by which obstacles are dilated.
        goal_dilation: radius (m) by which the goal category's cells are dilated.
        stg_radius: radius (m) of the ring on which the short-term goal is chosen.
        stop_distance: stop when the goal category is mapped and this near (m) its cells.
        turn_threshold_deg: turn instead of moving forward above this heading error.
        collision_threshold: a forward move advancing less (m) marks a collision.
        replan: ``"lazy"`` (reuse a field while it stays exact) or ``"always"``.
        slack: distance (m) the lazy test allows before it replans.
        horizon_factor: searches stop at this multiple of the agent's straight-line
            distance to its goal ...
        horizon_margin: ... plus this many metres.
        expose_plan: also write ``plan_goal_cells`` and ``plan_field`` each step (for
            pictures and videos of what the planner plans).
        solver: the distance-field solver (:data:`~torchnav.nav.grid_distance.SOLVERS`;
            ``auto``: numba on the CPU, the torch relaxation on an accelerator).

    Per-env state (buffers, sized on the first reset), each (B, M, M) unless noted:
    ``field`` the distance field (m) to ``goal_cells``, ``category_cells`` (uint8, as
    the map channel) and ``category_goal`` the goal category's mapped and dilated cells,
    ``planned_traversable`` the traversability the field was solved on,
    ``collision_map``, ``field_origin`` (B, 2) world x, y of both maps' cell (0, 0),
    ``last_pose`` (B, 3) and ``last_action`` (B,) of the previous step,
    ``collision_width`` (B,) SemExp's widening collision box, ``goal_distance`` (B,) the
    agent's field value and ``search_limit`` (B,) up to which the field is exact.

    Examples:
        >>> from torchrl.envs import TransformedEnv, Compose
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> from torchnav.sim.render_rgbd import RenderRGBD
        >>> from torchnav.perception.semantic_map import SemanticMap
        >>> env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2), Compose(
        ...     RenderRGBD(), SemanticMap(semantic_key="semantic_gt"), LocalPlanner()))
        >>> td = env.reset()
        >>> td = env.step(td.set("goal_world", td["pose"][:, :2] + 3.0))
        >>> bool(td["next", "goal_distance"].isfinite().all())  # planned a path for both envs
        True
    """

    def __init__(self, resolution: float = 0.05, obstacle_dilation: float = 0.15,
                 goal_dilation: float = 0.5, stg_radius: float = 0.25,
                 stop_distance: float = 0.25, turn_threshold_deg: float = 15.0,
                 collision_threshold: float = 0.20, replan: str = "lazy",
                 slack: float = 0.05, horizon_factor: float = 1.5,
                 horizon_margin: float = 2.0, expose_plan: bool = False, solver: str = "auto"):
        if replan not in REPLAN:
            raise ValueError(f"replan={replan!r}; allowed: {list(REPLAN)}")
        if solver not in SOLVERS:
            raise ValueError(f"solver={solver!r}; allowed: {list(SOLVERS)}")
        super().__init__(in_keys=[keys.LOCAL_MAP, keys.MAP_ORIGIN, keys.POSE, keys.GOAL_WORLD],
                         out_keys=[keys.GOAL_DISTANCE])
        self.res = resolution
        self.obs_r = round(obstacle_dilation / resolution)
        self.goal_r = round(goal_dilation / resolution)
        self.stg_r = max(1, round(stg_radius / resolution))
        self.stop_distance, self.slack = stop_distance, slack
        self.horizon_factor, self.horizon_margin = horizon_factor, horizon_margin
        self.turn = math.radians(turn_threshold_deg)
        self.collision_threshold = collision_threshold
        self.replan = replan
        self.expose_plan = expose_plan
        self.solver = solver
        for name in _STATE:
            self.register_buffer(name, None)
        self.replans = 0  # fields solved since construction (for benchmarks)

    # ---------------------------------------------------------------- per-env state
    def _ensure_state(self, b: int, m: int, device) -> None:
        if self.field is not None and self.field.shape[0] == b and self.field.shape[-1] == m:
            return
        for name in ("goal_cells", "category_cells", "category_goal", "planned_traversable",
                     "collision_map"):
            dtype = torch.uint8 if name == "category_cells" else torch.bool
            setattr(self, name, torch.empty(b, m, m, dtype=dtype, device=device))
        self.field = torch.empty(b, m, m, device=device)
        self.field_origin = torch.empty(b, 2, device=device)
        self.last_pose = torch.empty(b, 3, device=device)
        self.last_action = torch.empty(b, dtype=torch.long, device=device)
        self.collision_width = torch.empty(b, dtype=torch.long, device=device)
        self.goal_distance = torch.empty(b, device=device)
        self.search_limit = torch.empty(b, device=device)
        self.reset_envs(torch.ones(b, dtype=torch.bool, device=device))  # the fresh values

    def reset_envs(self, mask: torch.Tensor) -> None:
        """Forget plans, collisions and the last move of the envs in ``mask`` (B,): their
        state is a fresh planner's."""
        if self.field is None:
            return
        envs = mask.nonzero()[:, 0]  # index_fill_: 40x faster than a masked fill on the CPU
        for name in ("goal_cells", "category_cells", "category_goal", "planned_traversable",
                     "collision_map"):
            getattr(self, name).index_fill_(0, envs, 0)
        for name in ("field", "goal_distance", "search_limit"):
            getattr(self, name).index_fill_(0, envs, math.inf)
        self.field_origin[mask] = math.nan
        self.last_pose[mask] = math.nan
        self.last_action[mask] = STOP
        self.collision_width[mask] = 1

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        lm = tensordict_reset[keys.LOCAL_MAP]
        b = lm.shape[0]
        self._ensure_state(b, lm.shape[-1], lm.device)
        self.reset_envs(reset_mask(tensordict, tensordict_reset))
        return self._write(tensordict_reset)

    def _write(self, td: TensorDictBase) -> TensorDictBase:
        if self.expose_plan:
            td.set(keys.PLAN_GOAL_CELLS, self.goal_cells.clone())
            td.set(keys.PLAN_FIELD, self.field.clone())
        return td.set(keys.GOAL_DISTANCE, self.goal_distance.clone())

    # ---------------------------------------------------------------- map bookkeeping
    def _cells(self, xy: torch.Tensor, origin: torch.Tensor) -> torch.Tensor:
        """Return (B, ..., 2) long (row, col) of world points ``xy`` (B, ..., 2)."""
        shape = (origin.shape[0],) + (1,) * (xy.dim() - 2) + (2,)
        return torch.floor((xy - origin.view(shape)) / self.res).long().flip(-1)

    def _follow_window(self, origin: torch.Tensor) -> torch.Tensor:
        """Shift the collision map of envs whose map window moved; return that mask."""
        moved = ~(self.field_origin == origin).all(-1)
        if bool(moved.any()):
            m = origin.shape[0], self.collision_map.shape[-1]
            shift = torch.round((origin - self.field_origin) / self.res).nan_to_num(0).long()
            idx = torch.arange(m[1], device=origin.device)
            rows = (idx[None, :] + shift[:, 1, None])[:, :, None]
            cols = (idx[None, :] + shift[:, 0, None])[:, None, :]
            inside = (rows >= 0) & (rows < m[1]) & (cols >= 0) & (cols < m[1])
            flat = rows.clamp(0, m[1] - 1) * m[1] + cols.clamp(0, m[1] - 1)
            shifted = self.collision_map.view(m[0], -1).gather(1, flat.view(m[0], -1))
            shifted = shifted.view_as(self.collision_map) & inside
            self.collision_map = torch.where(moved[:, None, None], shifted, self.collision_map)
            self.field_origin = torch.where(moved[:, None], origin, self.field_origin)
        return moved

    def _mark_collisions(self, pose: torch.Tensor, origin: torch.Tensor) -> None:
        """SemExp's collision map: a box ahead of a forward move that went nowhere."""
        last = self.last_pose
        tried = (self.last_action == FORWARD) & torch.isfinite(last[:, 0])
        stuck = tried & ((pose[:, :2] - last[:, :2]).norm(dim=-1) < self.collision_threshold)
        self.collision_width = torch.where(stuck, (self.collision_width + 2).clamp_max(5),
                                     torch.ones_like(self.collision_width))
        dev = pose.device  # no early return when none is stuck: it would sync the device
        length = torch.where(self.collision_width >= 5, 4, 2)[:, None, None]
        buf = torch.where(self.collision_width >= 5, 3, 4)[:, None, None]
        i = torch.arange(4, device=dev)[None, :, None]
        j = torch.arange(5, device=dev)[None, None, :]
        width = self.collision_width[:, None, None]
        ok = stuck[:, None, None] & (i < length) & (j < width)
        ahead = (i + buf).float() * self.res
        side = (j - width // 2).float() * self.res
        c, sn = torch.cos(last[:, 2])[:, None, None], torch.sin(last[:, 2])[:, None, None]
        x = last[:, 0, None, None] + ahead * c + side * sn
        y = last[:, 1, None, None] + ahead * sn - side * c
        rc = self._cells(torch.stack([x, y], -1).flatten(1, 2), origin)
        m = self.collision_map.shape[-1]
        ok = ok.flatten(1) & (rc >= 0).all(-1) & (rc < m).all(-1)
        flat = rc[..., 0].clamp(0, m - 1) * m + rc[..., 1].clamp(0, m - 1)
        col = self.collision_map.view(pose.shape[0], -1)
        col.scatter_(1, flat, col.gather(1, flat) | ok)

    # ---------------------------------------------------------------- planning
    def _goal_cells(self, lm: torch.Tensor, goal_cat: torch.Tensor, goal_rc: torch.Tensor
                    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Return the goal cells (B, M, M) and whether the goal category is mapped (B,).
        The dilated category cells are kept and redone only where the cells changed."""
        b, _, m, _ = lm.shape
        rows = torch.arange(b, device=lm.device)
        ids = torch.tensor(GOAL_CATEGORIES, device=lm.device)[goal_cat]
        cat = env_planes(lm, rows, category_channel(ids))  # uint8 0/1, as the map
        found = cat.flatten(1).amax(1) > 0
        redo = found & rows_differ(cat, self.category_cells)
        if bool(redo.any()):
            self.category_cells[redo] = cat[redo]
            self.category_goal[redo] = disk_dilation(cat[redo], self.goal_r)
        point = torch.zeros(b, m, m, dtype=torch.bool, device=lm.device)
        rc = goal_rc.clamp(0, m - 1)
        point[rows, rc[:, 0], rc[:, 1]] = True
        return rows_where(found, self.category_goal, point), found

    def _needs_plan(self, trav: torch.Tensor, goal: torch.Tensor, here: torch.Tensor,
                    moved: torch.Tensor) -> torch.Tensor:
        if self.replan == "always":
            return torch.ones_like(moved)
        b = trav.shape[0]
        rows = torch.arange(b, device=trav.device)
        d_here = self.field[rows, here[:, 0], here[:, 1]]
        env, r, c = true_cells(trav != self.planned_traversable)  # the changed cells
        through = torch.hypot((r - here[env, 0]).float(), (c - here[env, 1]).float()) \
            * self.res + self.field[env, r, c]
        bound = d_here[env] + self.slack
        # a newly blocked cell on a shortest path, or a freed cell next to one
        hit = (through <= bound) | (trav[env, r, c] & (through - 2 * self.res <= bound))
        risky = torch.zeros(b, dtype=torch.bool, device=trav.device)
        risky[env[hit]] = True
        past_limit = d_here + self.slack + 2 * self.res > self.search_limit
        stale = rows_differ(goal, self.goal_cells) | moved | ~torch.isfinite(d_here) \
            | past_limit
        return stale | risky

    def _plan(self, trav: torch.Tensor, goal: torch.Tensor, here: torch.Tensor
              ) -> tuple[torch.Tensor, torch.Tensor]:
        """Return the distance fields (R, M, M) of ``goal`` over ``trav`` and the limit
        (R,) up to which each is exact.

        Only cells nearer the goal than the agent matter (the short-term goal, the lazy
        test), so the search stops at ``horizon_factor`` x the straight-line distance
        from the agent to its nearest goal cell + ``horizon_margin``; a grid whose agent
        lies beyond that (or too near it for the lazy test) is solved again in full.
        """
        m = trav.shape[-1]
        idx = torch.arange(m, device=trav.device, dtype=torch.float32)
        sq = (idx[None, :, None] - here[:, 0, None, None]).square() \
            + (idx[None, None, :] - here[:, 1, None, None]).square()
        straight = torch.where(goal, sq, math.inf).flatten(1).amin(1).sqrt() * self.res
        limit = straight * self.horizon_factor + self.horizon_margin
        field = distance_fields(trav, goal, self.res, limit, self.solver)
        rows = torch.arange(trav.shape[0], device=trav.device)
        short = ~(field[rows, here[:, 0], here[:, 1]] + self.slack + 2 * self.res <= limit)
        if bool(short.any()):
            field[short] = distance_fields(trav[short], goal[short], self.res,
                                           solver=self.solver)
            limit = torch.where(short, math.inf, limit)
        return field, limit

    def _inv_call(self, td: TensorDictBase) -> TensorDictBase:
        lm, origin, pose = td[keys.LOCAL_MAP], td[keys.MAP_ORIGIN], td[keys.POSE]
        b, _, m, _ = lm.shape
        dev = lm.device
        self._ensure_state(b, m, dev)
        moved = self._follow_window(origin)
        self._mark_collisions(pose, origin)
        here = self._cells(pose[:, None, :2], origin)[:, 0].clamp(0, m - 1)
        obstacle = disk_dilation(lm[:, OBSTACLE], self.obs_r)  # uint8 0/1: no bool pass
        trav = (obstacle | self.collision_map).logical_not_() | lm[:, PAST].bool()
        step = torch.arange(-1, 2, device=dev)  # the agent's 3 x 3 cells, one write
        trav[torch.arange(b, device=dev)[:, None, None],
             (here[:, 0, None, None] + step[:, None]).clamp(0, m - 1),
             (here[:, 1, None, None] + step).clamp(0, m - 1)] = True
        goal_world = td[keys.GOAL_WORLD]
        bad = ~torch.isfinite(goal_world).all(-1)
        if bool(bad.any()):
            raise ValueError(f"{keys.GOAL_WORLD} must be finite world x, y (m); envs "
                             f"{bad.nonzero().flatten().tolist()} got "
                             f"{goal_world[bad].tolist()}")
        goal_rc = self._cells(goal_world[:, None], origin)[:, 0]
        goal, found = self._goal_cells(lm, td[keys.GOAL_CATEGORY], goal_rc)
        need = self._needs_plan(trav, goal, here, moved)
        if bool(need.any()):
            field, limit = self._plan(trav[need], goal[need], here[need])
            self.field[need], self.search_limit[need] = field, limit
            self.planned_traversable[need] = trav[need]
            self.goal_cells[need] = goal[need]
            self.replans += int(need.sum())
        action = self._action(here, pose, found)
        self.last_pose = pose.clone()
        return td.set(keys.ACTION, action)

    def _action(self, here: torch.Tensor, pose: torch.Tensor, found: torch.Tensor
                ) -> torch.Tensor:
        b, m = here.shape[0], self.field.shape[-1]
        r = self.stg_r
        k = torch.arange(-r, r + 1, device=here.device)
        off = torch.stack(torch.meshgrid(k, k, indexing="ij"), -1).view(-1, 2)
        off = off[(off.square().sum(-1) <= r * r) & (off.abs().sum(-1) > 0)]
        cells = here[:, None] + off[None]
        inside = ((cells >= 0) & (cells < m)).all(-1)
        flat = cells[..., 0].clamp(0, m - 1) * m + cells[..., 1].clamp(0, m - 1)
        rows = torch.arange(b, device=here.device)
        d_here = self.field[rows, here[:, 0], here[:, 1]]
        d = torch.where(inside, self.field.view(b, -1).gather(1, flat), math.inf)
        best = d.argmin(1)
        stg = cells[rows, best]
        delta = (stg - here).flip(-1).float()  # (dx, dy) in cells
        action = heading_action(delta, pose[:, 2], self.turn)
        unreachable = ~torch.isfinite(d_here)
        if bool(unreachable.any()):  # head for the first goal cell
            goal_xy = self.goal_cells.flatten(1).view(torch.uint8).argmax(1)  # no float copy
            fallback = torch.stack([goal_xy % m, goal_xy // m], -1) - here.flip(-1)
            action = torch.where(unreachable, heading_action(fallback.float(), pose[:, 2],
                                                             self.turn), action)
        self.goal_distance = d_here
        return torch.where(found & (d_here <= self.stop_distance), STOP, action)

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase
              ) -> TensorDictBase:
        self.last_action = tensordict[keys.ACTION].reshape(-1).clone()
        return self._write(next_tensordict)

    def transform_input_spec(self, input_spec: Composite) -> Composite:
        """The env below takes ``action``; the planner's user gives ``goal_world``."""
        input_spec = input_spec.clone()
        actions = input_spec["full_action_spec"]
        del actions[keys.ACTION]
        actions[keys.GOAL_WORLD] = Unbounded((*input_spec.shape, 2), device=input_spec.device)
        return input_spec

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        shape, dev = observation_spec.shape, observation_spec.device
        observation_spec[keys.GOAL_DISTANCE] = Unbounded(shape, device=dev)
        if self.expose_plan:
            m = observation_spec[keys.LOCAL_MAP].shape[-1]
            observation_spec[keys.PLAN_GOAL_CELLS] = Binary(m, (*shape, m, m), dtype=torch.bool,
                                                            device=dev)
            observation_spec[keys.PLAN_FIELD] = Unbounded((*shape, m, m), device=dev)
        return observation_spec
