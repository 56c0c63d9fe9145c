"""Episode runner: drive a batched env with a policy and collect per-episode records.

The env is an ObjectNavEnv or a TransformedEnv chain over one, stepped at low level
(one action per step) or by ``MacroStep`` (one long-term goal per step). Traces come
from the chain's :class:`TraceRecorder` (one is appended if the chain has none), so the
loop does no Python work per env and step; finished episodes are copied out once.

>>> from torchnav.sim.env import ObjectNavEnv
>>> from torchnav.nav.oracle import GeodesicOracle
>>> env = ObjectNavEnv("val_mini", num_envs=2)
>>> recs = run_episodes(env, GeodesicOracle(env), num_episodes=2, progress=False)
>>> len(recs), all(r.success for r in recs), recs[0].failure
(2, True, 'success')
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from torchrl.envs import TransformedEnv
from tqdm import tqdm

from torchnav import keys
from torchnav.env_layers import env_layers, transforms_of
from torchnav.eval.failures import failure_mode
from torchnav.eval.metrics import EpisodeTrace, episode_metrics
from torchnav.eval.trace_recorder import TraceRecorder
from torchnav.sim.env import ObjectNavEnv


@dataclass(frozen=True)
class EpisodeRecord:
    """The trace and outcome of one finished episode.

    Attributes:
        episode_index: index of the episode in its source (``episode_index`` key).
        episode_id: the episode's id in its split.
        scene_id: scene id of the house.
        object_category: goal category name.
        geodesic_distance: geodesic metres from the start to the success region.
        success: the episode succeeded (stop called inside the success region).
        distance: (T + 1,) geodesic metres to the success region after each of the T
            steps, index 0 at the start.
        path_length: (T + 1,) metres travelled after each step, index 0 at the start (0).
        stopped: the agent called stop.
        goal_seen: the goal category reached the semantic map; None when the chain has
            no map.
        wrong_floor: the episode ended on another storey than the episode's.

    Examples:
        >>> import torch
        >>> rec = EpisodeRecord(3, "12", "tn2-s000003-f1-A", "chair", 0.75, True,
        ...                     distance=torch.tensor([0.75, 0.5, 0.25, 0.0]),
        ...                     path_length=torch.tensor([0.0, 0.25, 0.5, 0.75]), stopped=True)
        >>> rec.num_steps, rec.failure
        (3, 'success')
        >>> row = rec.as_row()
        >>> row["steps"], row["spl"], row["dts"], row["reached"]
        (3, 1.0, 0.0, True)
        >>> EpisodeRecord(3, "12", "tn2-s000003-f1-A", "chair", 0.75, False,
        ...               distance=torch.tensor([0.75, 0.5]), path_length=torch.tensor([0.0, 0.25]),
        ...               stopped=True).failure  # stopped outside the success region
        'wrong_object'
    """

    episode_index: int
    episode_id: str
    scene_id: str
    object_category: str
    geodesic_distance: float
    success: bool
    distance: torch.Tensor  # (T + 1,) after each step, index 0 at the start
    path_length: torch.Tensor  # (T + 1,)
    stopped: bool = False  # the agent called stop
    goal_seen: bool | None = None  # the goal category reached the map (None: no map)
    wrong_floor: bool = False  # ended on another storey than the episode's

    @property
    def num_steps(self) -> int:
        return int(self.distance.shape[0]) - 1

    @property
    def failure(self) -> str:
        """What the episode's end looked like (see :func:`failure_mode`)."""
        return failure_mode(self.success, self.stopped, self.wrong_floor, self.goal_seen,
                            self.path_length)

    def as_row(self, spl_extra: float = 0.0) -> dict:
        """Return the JSON record of the episode: ids, category, distance, steps, path
        length, failure mode, whether the goal category reached the map (``goal_seen``,
        None without a map) and whether the agent ever stood in the success region
        (``reached``), and its metrics (SR, SPL, DTS and the D- variants; SPL's reference
        length is ``geodesic_distance + spl_extra``, see
        :func:`~torchnav.eval.metrics.spl_extra`)."""
        per = episode_metrics(traces([self]), spl_extra=spl_extra)
        row = {"episode_index": self.episode_index, "episode_id": self.episode_id,
               "scene_id": self.scene_id, "category": self.object_category,
               "geodesic_distance": self.geodesic_distance, "steps": self.num_steps,
               "path_length": float(self.path_length[-1]), "failure": self.failure,
               "goal_seen": self.goal_seen, "reached": bool(self.distance.min() <= 0)}
        row.update({k: float(v[0]) for k, v in per.items()})
        return row


def traces(records: list[EpisodeRecord]) -> EpisodeTrace:
    """Return the padded :class:`EpisodeTrace` of a list of records."""
    return EpisodeTrace.from_sequences(
        [r.distance for r in records], [r.path_length for r in records],
        [r.success for r in records], [r.geodesic_distance for r in records])


def objectnav_env(env) -> ObjectNavEnv:
    """Return the ObjectNavEnv at the bottom of a chain."""
    return [e for e in env_layers(env) if isinstance(e, ObjectNavEnv)][0]


def _recorder(env) -> tuple[object, TraceRecorder]:
    found = transforms_of(env, TraceRecorder)
    if found:
        return env, found[0]
    rec = TraceRecorder(objectnav_env(env).max_steps)
    return TransformedEnv(env, rec), rec


def iter_episodes(env, policy: Callable[[TensorDictBase], TensorDictBase],
                  num_episodes: int, progress: bool = True) -> Iterator[EpisodeRecord]:
    """Yield each finished episode's record as soon as it ends, ``num_episodes`` in all.

    Exactly ``num_episodes`` episodes are handed out: once they are, an env whose episode
    ends is not restarted but stays idle (frozen, as after done), and envs beyond
    ``num_episodes`` at the start idle from the first step, so no env runs another copy
    of an episode. Episode indices in the source's ``skip`` set (a resumed run) are not
    handed out.

    >>> from torchnav.sim.env import ObjectNavEnv
    >>> from torchnav.nav.oracle import GeodesicOracle
    >>> env = ObjectNavEnv("val_mini", num_envs=3)
    >>> recs = list(iter_episodes(env, GeodesicOracle(env), num_episodes=2, progress=False))
    >>> sorted(r.episode_index for r in recs) == sorted(env.source.order[:2])  # handed out
    True
    >>> env.steps[2].item()  # env 2 idled
    0
    """
    base = objectnav_env(env)
    if not base.source.sample:
        left = len(set(range(len(base.source))) - base.source.skip)
        if num_episodes > left:
            raise ValueError(f"num_episodes={num_episodes} but the split has only {left} "
                             "episodes left to run")
    env, rec = _recorder(env)
    n = base.batch_size[0]
    bar = tqdm(total=num_episodes, disable=not progress, desc="episodes")
    td = env.reset()
    running = torch.arange(n, device=base.device) < num_episodes  # envs of counted episodes
    handed, found = int(running.sum()), 0
    if not bool(running.all()):
        _idle(base, ~running)
    while found < num_episodes:
        nxt = env.step(policy(td))["next"]
        done = nxt["done"].view(n) & running
        if not bool(done.any()):
            td = nxt
            continue
        for i in torch.nonzero(done).view(-1).tolist():
            ep = base.episodes[i]
            t = int(nxt[keys.EPISODE_STEPS][i].clamp_max(base.max_steps))
            yield EpisodeRecord(
                int(nxt[keys.EPISODE_INDEX][i]), ep.episode_id, ep.scene_id,
                ep.object_category, ep.geodesic_distance, bool(nxt[keys.SUCCESS][i]),
                rec.distance[i, : t + 1].cpu().clone(), rec.path[i, : t + 1].cpu().clone(),
                stopped=bool(nxt["terminated"][i]),
                goal_seen=bool(rec.seen[i]) if keys.LOCAL_MAP in nxt else None,
                wrong_floor=int(nxt[keys.STOREY][i]) != ep.floor_id)
            found += 1
            bar.update(1)
        restart = done & (done.long().cumsum(0) <= num_episodes - handed)  # the rest idle
        handed += int(restart.sum())
        running = (running & ~done) | restart
        td = (env.reset(nxt.clone().set("_reset", restart[:, None].clone()))
              if bool(restart.any()) else nxt)
    bar.close()


def _idle(base: ObjectNavEnv, envs: torch.Tensor) -> None:
    """Freeze the episodes of ``envs`` (a mask) as if they had ended: the env takes no
    step for them (and ``MacroStep`` stops early once only they are left)."""
    base.ended[envs, 0] = True


def run_episodes(env, policy: Callable[[TensorDictBase], TensorDictBase], num_episodes: int,
                 progress: bool = True) -> list[EpisodeRecord]:
    """Return the records of ``num_episodes`` episodes, sorted by episode index."""
    return sorted(iter_episodes(env, policy, num_episodes, progress),
                  key=lambda r: r.episode_index)
