"""``ObjectNavEnv``: the batched TorchRL env of the embedded simulator.

Actions (Habitat ObjectNav): 0 stop, 1 forward 0.25 m, 2 turn left 30 deg, 3 turn right
30 deg. A forward move is checked against the navigable grid (agent radius 0.18 m) at
four points along the segment; a blocked move leaves the agent in place (or, with
``sliding=True``, moves it along whichever axis is free). The agent's height follows
the floor and the stair steps under it. An episode ends when stop is called or after
``max_steps`` actions; a finished env ignores further actions and keeps reporting its
final state until it is reset. Each env is reset on its own and takes the next
episode of its :class:`EpisodeSource`.
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from torchnav import keys
from torchnav.categories import GOAL_CATEGORIES
from torchnav.sim.episode_source import EpisodeSource, episode_problem
from torchnav.sim.episodes import Episode
from torchnav.sim.occupancy import RESOLUTION
from torchnav.sim.scene_batch import SceneBatch
from torchnav.sim.scene_store import SceneStore

NUM_ACTIONS = 4
STOP, FORWARD, LEFT, RIGHT = 0, 1, 2, 3


class ObjectNavEnv(EnvBase):
    """Batched ObjectNav env over procedurally generated houses (CPU or CUDA).

    Observations: ``pose`` (x, y, yaw; Gaussian noise of ``pose_noise_std`` = (metres,
    radians) if set), ``goal_category``, ``floor_height`` and ``storey``; evaluation
    quantities ``distance_to_goal``, ``success``, ``path_length``, ``episode_steps``,
    ``collided``, ``episode_index`` and ``start_distance`` are written too (privileged:
    for metrics and rewards, not for policies). ``RenderRGBD`` adds the camera images.

    Reward: the geodesic metres gained toward the success region by the step (0 where
    a distance is infinite or the episode had ended), the same dense signal as the
    gymnasium view's, so a stock ``RewardSum`` sums progress. The study's rewards are
    transforms on top (:class:`~torchnav.rewards.ObjectNavReward`, types 1 and 2, in
    ``torchnav.chains.policy_env``), which replace it.

    Args:
        split: episode split of the default source (``"val_mini"``, ``"val"``, ``"train"``,
            ...; ``"train"`` samples episodes); ignored when ``source`` is given.
        num_envs: number of envs in the batch (>= 1).
        device: device of the simulator state and of every output tensor.
        max_steps: actions per episode before it is truncated (>= 1).
        forward_step: length of a forward move, metres (> 0).
        turn_angle_deg: angle of a left or right turn, degrees, in (0, 360).
        sliding: if True, a blocked forward move slides along a free axis instead of
            leaving the agent in place.
        pose_noise_std: std of the Gaussian noise added to the observed pose, as (metres
            for x and y, radians for yaw); (0, 0) observes the true pose.
        seed: seed of the episode source (when built here) and of the pose noise.
        source: where episodes come from; default: ``EpisodeSource(split, store, seed)``.
        store: scene cache; default: the source's store, else a fresh
            :class:`SceneStore` (must be the source's own store if both are given).

    Examples:
        >>> env = ObjectNavEnv("val_mini", num_envs=2)
        >>> td = env.reset()
        >>> td = env.step(td.set("action", torch.tensor([1, 2])))
        >>> td["next", "episode_steps"].tolist()
        [1, 1]
    """

    batch_locked = True

    def __init__(self, split: str = "val_mini", num_envs: int = 1, device: str | None = "cpu",
                 max_steps: int = 500, forward_step: float = 0.25, turn_angle_deg: float = 30.0,
                 sliding: bool = False, pose_noise_std: tuple[float, float] = (0.0, 0.0),
                 seed: int = 0, source: EpisodeSource | None = None,
                 store: SceneStore | None = None):
        super().__init__(device=device, batch_size=torch.Size([num_envs]))
        if num_envs < 1:
            raise ValueError(f"num_envs={num_envs} must be >= 1")
        if max_steps < 1:
            raise ValueError(f"max_steps={max_steps} must be >= 1")
        if forward_step <= 0 or not 0 < turn_angle_deg < 360:
            raise ValueError(f"forward_step={forward_step} must be > 0 and turn_angle_deg="
                             f"{turn_angle_deg} in (0, 360)")
        if source is not None and store is not None and source.store is not store:
            raise ValueError("store: pass the same SceneStore as the source's (or only one)")
        # ``is None`` tests: a sampled source holds no episodes, so it is falsy (len 0)
        if store is None:
            store = source.store if source is not None else SceneStore()
        self.store = store
        self.source = source if source is not None else EpisodeSource(split, store, seed)
        self.max_steps, self.forward_step = max_steps, forward_step
        self.turn = math.radians(turn_angle_deg)
        self.sliding = sliding
        self.pose_noise_std = tuple(float(v) for v in pose_noise_std)
        n, dev = num_envs, self.device
        f32 = dict(dtype=torch.float32, device=dev)
        i64 = dict(dtype=torch.int64, device=dev)
        self.pose_true = torch.zeros(n, 3, **f32)
        self.floor_z = torch.zeros(n, **f32)
        self.storey = torch.zeros(n, **i64)
        self.goal = torch.zeros(n, **i64)
        self.steps = torch.zeros(n, **i64)
        self.path = torch.zeros(n, **f32)
        self.episode_index = torch.zeros(n, **i64)
        self.start_distance = torch.zeros(n, **f32)
        self.ended = torch.zeros(n, 3, dtype=torch.bool, device=dev)  # stop, limit, success
        self.stair_split = torch.full((n,), float("inf"), **f32)
        self.origin = torch.zeros(n, 2, **f32)
        self.navigable = torch.zeros(n, 1, 1, 1, dtype=torch.bool, device=dev)
        self.height = torch.zeros(n, 1, 1, 1, **f32)
        self.field = torch.full((n, 1, 1, 1), float("inf"), **f32)
        self.scene_batch = SceneBatch.empty(n, 64, dev)
        self.episodes: list[Episode | None] = [None] * n
        self._noise = torch.Generator(device=dev).manual_seed(seed)
        self._make_specs()

    def _make_specs(self) -> None:
        n, dev = self.batch_size, self.device
        self.observation_spec = Composite(
            {
                keys.POSE: Unbounded((*n, 3), device=dev),
                keys.GOAL_CATEGORY: Categorical(len(GOAL_CATEGORIES), n, device=dev),
                keys.FLOOR_HEIGHT: Unbounded(n, device=dev),
                keys.STOREY: Bounded(0, 1, n, dtype=torch.int64, device=dev),
                keys.DISTANCE_TO_GOAL: Unbounded(n, device=dev),
                keys.SUCCESS: Categorical(2, n, dtype=torch.bool, device=dev),
                keys.PATH_LENGTH: Unbounded(n, device=dev),
                keys.EPISODE_STEPS: Unbounded(n, dtype=torch.int64, device=dev),
                keys.COLLIDED: Categorical(2, n, dtype=torch.bool, device=dev),
                keys.EPISODE_INDEX: Unbounded(n, dtype=torch.int64, device=dev),
                keys.START_DISTANCE: Unbounded(n, device=dev),
            },
            shape=n,
        )
        self.action_spec = Categorical(NUM_ACTIONS, n, device=dev)
        self.reward_spec = Unbounded((*n, 1), device=dev)
        self.done_spec = Composite(
            {k: Categorical(2, (*n, 1), dtype=torch.bool, device=dev)
             for k in ("done", "terminated", "truncated")},
            shape=n,
        )

    # ----------------------------------------------------------------- grid lookups
    def _flat_cells(self, xy: torch.Tensor, storey: torch.Tensor):
        """Return flat indices into (B, S, Gy, Gx) grids and an in-bounds mask."""
        _, s_max, gy, gx = self.navigable.shape
        rc = torch.floor((xy - self.origin[:, None]) / RESOLUTION).long()
        col, row = rc[..., 0], rc[..., 1]
        inside = (col >= 0) & (col < gx) & (row >= 0) & (row < gy)
        b = torch.arange(xy.shape[0], device=xy.device)[:, None]
        flat = ((b * s_max + storey[:, None]) * gy + row.clamp(0, gy - 1)) * gx + col.clamp(
            0, gx - 1)
        return flat, inside

    def _lookup(self, grid: torch.Tensor, xy: torch.Tensor, storey: torch.Tensor, fill):
        flat, inside = self._flat_cells(xy, storey)
        return torch.where(inside, grid.reshape(-1)[flat], torch.as_tensor(fill, device=xy.device,
                                                                            dtype=grid.dtype))

    def _storey_at(self, floor_z: torch.Tensor) -> torch.Tensor:
        """Return (B,) the storey of walking heights ``floor_z`` (two-storey houses split
        at the stairs' mid height; a one-storey house keeps the current storey)."""
        return torch.where(torch.isfinite(self.stair_split),
                           (floor_z > self.stair_split).long(), self.storey)

    def _free(self, start: torch.Tensor, end: torch.Tensor, storey: torch.Tensor):
        """True where segments start->end, (B, 2) or (B, M, 2), stay navigable.

        Samples every cell length along the segment (at least four points)."""
        n = max(4, math.ceil(self.forward_step / RESOLUTION))
        f = torch.arange(1, n + 1, device=start.device, dtype=torch.float32) / n
        pts = start[..., None, :] + (end - start)[..., None, :] * f[:, None]
        flat = pts.reshape(pts.shape[0], -1, 2)
        ok = self._lookup(self.navigable, flat, storey, False).view(pts.shape[:-1])
        return ok.all(-1)

    # ----------------------------------------------------------------- reset / step
    def _load(self, i: int, index: int, ep: Episode) -> None:
        problem = episode_problem(self.store, ep)
        if problem is not None:
            raise ValueError(f"episode {ep.episode_id} in {ep.scene_id}: {problem}")
        data = self.store.scene(ep.scene_id)
        house, grid = data.house, data.grid
        field = self.store.goal_field(ep.scene_id, ep.goal, ep.floor_id)
        s, gy, gx = grid.navigable.shape
        self._grow(s, gy, gx)
        self.navigable[i] = False
        self.height[i] = 0.0
        self.field[i] = float("inf")
        dev = self.device
        self.navigable[i, :s, :gy, :gx] = torch.from_numpy(grid.navigable).to(dev)
        self.height[i, :s, :gy, :gx] = torch.from_numpy(grid.height).nan_to_num(0.0).to(dev)
        self.field[i, :s, :gy, :gx] = torch.from_numpy(field).to(dev)
        self.origin[i] = torch.tensor(grid.origin, device=dev)
        self.stair_split[i] = (sum(z[0] for z in house.storeys[:2]) / 2 if house.num_storeys > 1
                               else float("inf"))
        self.scene_batch = self.scene_batch.write(torch.tensor([i]), [house])
        x, y, z = ep.start_position
        self.pose_true[i] = torch.tensor([x, y, ep.start_yaw], device=dev)
        self.floor_z[i] = z
        self.storey[i] = ep.floor_id
        self.goal[i] = ep.goal
        self.steps[i] = 0
        self.path[i] = 0.0
        self.ended[i] = False
        self.episode_index[i] = index
        self.start_distance[i] = ep.geodesic_distance
        self.episodes[i] = ep

    def _grow(self, s: int, gy: int, gx: int) -> None:
        _, s0, gy0, gx0 = self.navigable.shape
        if s <= s0 and gy <= gy0 and gx <= gx0:
            return
        shape = (self.batch_size[0], max(s, s0), max(gy, gy0), max(gx, gx0))
        for name, fill in (("navigable", False), ("height", 0.0), ("field", float("inf"))):
            old = getattr(self, name)
            new = torch.full(shape, fill, dtype=old.dtype, device=old.device)
            new[:, :s0, :gy0, :gx0] = old
            setattr(self, name, new)

    def _distance(self) -> torch.Tensor:
        """Return (B,) the geodesic distance (m) of the true poses to the success regions."""
        return self._lookup(self.field, self.pose_true[:, None, :2], self.storey,
                            float("inf"))[:, 0]

    def _observation(self) -> TensorDict:
        dist = self._distance()
        pose = self.pose_true
        if any(self.pose_noise_std):
            sx, syaw = self.pose_noise_std
            noise = torch.randn(pose.shape, generator=self._noise, device=pose.device)
            pose = pose + noise * torch.tensor([sx, sx, syaw], device=pose.device)
        return TensorDict(
            {
                keys.POSE: pose.clone(),
                keys.GOAL_CATEGORY: self.goal.clone(),
                keys.FLOOR_HEIGHT: self.floor_z.clone(),
                keys.STOREY: self.storey.clone(),
                keys.DISTANCE_TO_GOAL: dist,
                keys.PATH_LENGTH: self.path.clone(),
                keys.EPISODE_STEPS: self.steps.clone(),
                keys.EPISODE_INDEX: self.episode_index.clone(),
                keys.START_DISTANCE: self.start_distance.clone(),
            },
            batch_size=self.batch_size,
            device=self.device,
        )

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        n = self.batch_size[0]
        mask = None
        if tensordict is not None and "_reset" in tensordict:
            mask = tensordict.get("_reset").reshape(n)
        ids = range(n) if mask is None else torch.nonzero(mask).view(-1).tolist()
        for i in ids:
            index, ep = self.source.next()
            self._load(i, index, ep)
        out = self._observation()
        false = torch.zeros(n, dtype=torch.bool, device=self.device)
        out.set(keys.SUCCESS, false.clone())
        out.set(keys.COLLIDED, false.clone())
        for k in ("done", "terminated", "truncated"):
            out.set(k, false[:, None].clone())
        return out

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get(keys.ACTION).reshape(self.batch_size[0])
        if action.is_floating_point() or action.dtype == torch.bool:
            raise ValueError(f"action dtype {action.dtype}: actions must be integers in 0..3")
        action = action.long()
        if bool(((action < 0) | (action >= NUM_ACTIONS)).any()):
            raise ValueError(f"action={action.tolist()}: every action must be in 0..3 "
                             "(0 stop, 1 forward, 2 left, 3 right)")
        live = ~(self.ended[:, 0] | self.ended[:, 1])
        pose = self.pose_true
        before = self._distance()
        turn = (action == LEFT).float() - (action == RIGHT).float()
        yaw = pose[:, 2] + self.turn * turn * live
        yaw = torch.where(turn != 0, torch.atan2(torch.sin(yaw), torch.cos(yaw)), pose[:, 2])
        fwd = (action == FORWARD) & live
        xy = pose[:, :2]
        delta = self.forward_step * torch.stack([torch.cos(yaw), torch.sin(yaw)], -1)
        target = xy + delta
        ok = self._free(xy, target, self.storey)
        if self.sliding:
            for axis in (0, 1):
                alt = xy + delta * torch.nn.functional.one_hot(torch.tensor(axis), 2).to(xy)
                alt_ok = self._free(xy, alt, self.storey) & ~ok
                target = torch.where(alt_ok[:, None], alt, target)
                ok = ok | alt_ok
        # on the stairs a move may change storey: its end must be navigable on that one too
        target_z = self._lookup(self.height, target[:, None], self.storey, 0.0)[:, 0]
        target_storey = self._storey_at(target_z)
        ok = ok & self._lookup(self.navigable, target[:, None], target_storey, False)[:, 0]
        moved = fwd & ok
        new_xy = torch.where(moved[:, None], target, xy)
        self.path += torch.where(moved, (new_xy - xy).norm(dim=-1), torch.zeros_like(self.path))
        self.pose_true = torch.cat([new_xy, yaw[:, None]], -1)
        self.floor_z = torch.where(moved, target_z, self.floor_z)
        self.storey = self._storey_at(self.floor_z)
        self.steps += live.long()
        out = self._observation()
        stop = (action == STOP) & live
        success = stop & (out[keys.DISTANCE_TO_GOAL] <= 0.0)
        truncated = live & ~stop & (self.steps >= self.max_steps)
        self.ended |= torch.stack([stop, truncated, success], -1)
        out.set(keys.SUCCESS, self.ended[:, 2].clone())
        out.set(keys.COLLIDED, fwd & ~ok)
        after = out[keys.DISTANCE_TO_GOAL]
        gained = torch.where(live & before.isfinite() & after.isfinite(), before - after, 0.0)
        out.set("reward", gained[:, None])
        out.set("terminated", self.ended[:, :1].clone())
        out.set("truncated", self.ended[:, 1:2].clone())
        out.set("done", (self.ended[:, 0] | self.ended[:, 1])[:, None])
        return out

    _STATE = ("pose_true", "floor_z", "storey", "goal", "steps", "path", "episode_index",
              "start_distance", "ended", "stair_split", "origin", "navigable", "height", "field")

    def to(self, device) -> ObjectNavEnv:
        """Move the env, its simulator state and scene tensors to ``device``."""
        super().to(device)
        dev = torch.device(device)
        for name in self._STATE:
            setattr(self, name, getattr(self, name).to(dev))
        self.scene_batch = self.scene_batch.to(dev)
        self._noise = torch.Generator(device=dev).manual_seed(int(self._noise.initial_seed()))
        return self

    def _set_seed(self, seed: int | None) -> None:
        seed = 0 if seed is None else int(seed)
        self.source.seed(seed)
        self._noise.manual_seed(seed)

    def camera_state(self) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Return true (pose, floor height, storey) of every env, for the renderer."""
        return self.pose_true, self.floor_z, self.storey
