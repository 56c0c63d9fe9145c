"""Episode runner: drive a batched env with a policy and record per-episode traces.

Each env writes its distance-to-goal and path length into a (B, max_steps + 1) trace
buffer indexed by its step counter, so the loop has no Python work per env and step;
finished episodes are copied out once, when they end.

>>> from torchnav.sim.env import ObjectNavEnv
>>> from torchnav.nav.oracle import GeodesicOracle
>>> env = ObjectNavEnv("val_mini", num_envs=2)
>>> recs = run_episodes(env, GeodesicOracle(env), num_episodes=2, progress=False)
>>> len(recs), all(r.success for r in recs)
(2, True)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tqdm import tqdm

from torchnav import keys
from torchnav.eval.metrics import EpisodeTrace


@dataclass(frozen=True)
class EpisodeRecord:
    """The trace of one finished episode."""

    episode_index: int
    episode_id: str
    scene_id: str
    object_category: str
    geodesic_distance: float
    success: bool
    distance: torch.Tensor  # (T + 1,) after each step, index 0 at the start
    path_length: torch.Tensor  # (T + 1,)

    @property
    def num_steps(self) -> int:
        return int(self.distance.shape[0]) - 1


def traces(records: list[EpisodeRecord]) -> EpisodeTrace:
    """Return the padded :class:`EpisodeTrace` of a list of records."""
    return EpisodeTrace.from_sequences(
        [r.distance for r in records], [r.path_length for r in records],
        [r.success for r in records], [r.geodesic_distance for r in records])


def run_episodes(env, policy: Callable[[TensorDictBase], TensorDictBase], num_episodes: int,
                 progress: bool = True, skip: set[int] | None = None) -> list[EpisodeRecord]:
    """Run ``policy`` until ``num_episodes`` distinct episode indices have finished.

    ``env`` is an ObjectNavEnv or a TransformedEnv over one; ``skip`` holds episode
    indices already done (a resumed run), which are run but not returned twice.
    """
    base = getattr(env, "base_env", env)
    if not base.source.sample:
        left = len(set(range(len(base.source))) - set(skip or ()))
        if num_episodes > left:
            raise ValueError(f"num_episodes={num_episodes} but the split has only {left} "
                             "episodes left to run")
    n = base.batch_size[0]
    t_max = base.max_steps + 1
    dist = torch.zeros(n, t_max, device=base.device)
    path = torch.zeros(n, t_max, device=base.device)
    rows = torch.arange(n, device=base.device)
    done_ids: set[int] = set(skip or ())
    out: list[EpisodeRecord] = []
    bar = tqdm(total=num_episodes, disable=not progress, desc="episodes")
    td = env.reset()

    def record_start(td, mask):
        dist[mask, 0] = td[keys.DISTANCE_TO_GOAL][mask]
        path[mask, 0] = 0.0

    record_start(td, torch.ones(n, dtype=torch.bool, device=base.device))
    while len(out) < num_episodes:
        td = policy(td)
        nxt = env.step(td)["next"]
        steps = nxt[keys.EPISODE_STEPS].clamp_max(t_max - 1)
        dist[rows, steps] = nxt[keys.DISTANCE_TO_GOAL]
        path[rows, steps] = nxt[keys.PATH_LENGTH]
        done = nxt["done"].view(n)
        if not bool(done.any()):
            td = nxt
            continue
        for i in torch.nonzero(done).view(-1).tolist():
            index = int(nxt[keys.EPISODE_INDEX][i])
            if index in done_ids or len(out) >= num_episodes:
                continue
            done_ids.add(index)
            ep = base.episodes[i]
            t = int(steps[i])
            out.append(EpisodeRecord(index, ep.episode_id, ep.scene_id, ep.object_category,
                                     ep.geodesic_distance, bool(nxt[keys.SUCCESS][i]),
                                     dist[i, : t + 1].cpu().clone(),
                                     path[i, : t + 1].cpu().clone()))
            bar.update(1)
        reset_td = nxt.clone().set("_reset", done[:, None].clone())
        fresh = env.reset(reset_td)
        td = fresh
        record_start(fresh, done)
    bar.close()
    return sorted(out, key=lambda r: r.episode_index)
