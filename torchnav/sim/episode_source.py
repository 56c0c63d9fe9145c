"""Where envs get their episodes: a frozen split house by house in turn, or SemExp-style
sampling.

A frozen split is handed out in :func:`interleaved_order`: the first episode of every
house, then the second of every house, and so on. So any first ``N`` episodes (a run
capped by ``eval.num_episodes``, or a long run stopped early) spread over the houses
instead of covering the first few.

SemExp's training rule: a random house of the split, a storey, a goal category present
on it, and a start on that storey's navigable floor at least 1.5 m (geodesic) from the
success region. The frozen splits hold starts 1.5 m clear of the region under every
success rule (:data:`~torchnav.sim.geodesic.SUCCESS_RULES`), so each rule can be run on
them; an episode's ``geodesic_distance`` is measured under the rule it is run with.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from torchnav.categories import CATEGORIES, GOAL_CATEGORIES
from torchnav.sim.episodes import Episode, is_split_file, load_split
from torchnav.sim.scene_store import SceneStore

# Gibson-val-like goal mix (chair, couch, potted plant, bed, toilet, tv)
GOAL_WEIGHTS = (0.30, 0.15, 0.15, 0.15, 0.15, 0.10)


def interleaved_order(episodes: tuple[Episode, ...] | list[Episode]) -> tuple[int, ...]:
    """Return the split indices in hand-out order: round-robin over the houses (in the
    order each first appears), each house's episodes in split order.

    >>> from types import SimpleNamespace as E
    >>> interleaved_order([E(scene_id=s) for s in "aaabbc"])
    (0, 3, 5, 1, 4, 2)
    """
    by_house: dict[str, list[int]] = {}
    for i, ep in enumerate(episodes):
        by_house.setdefault(ep.scene_id, []).append(i)
    rounds = max((len(v) for v in by_house.values()), default=0)
    return tuple(v[r] for r in range(rounds) for v in by_house.values() if r < len(v))


def sample_episode(store: SceneStore, scene_id: str, rng: np.random.Generator,
                   episode_id: str, min_distance: float = 1.5, max_distance: float = np.inf,
                   goal_weights=GOAL_WEIGHTS, storey: int | None = None,
                   rules: tuple[str, ...] = ()) -> Episode | None:
    """Return a random valid episode in a scene, or None if the scene has none.

    Args:
        store: scene cache (grids and goal fields).
        scene_id: the scene to sample in.
        rng: generator of every draw (storey order, goal, start cell, yaw).
        episode_id: id given to the episode.
        min_distance: least geodesic metres from the start to the success region.
        max_distance: most geodesic metres from the start to the success region.
        goal_weights: weight of each goal category (renormalised over the categories
            present on the storey).
        storey: the storey to sample on; None tries the storeys in random order.
        rules: success rules whose regions the start must also keep ``min_distance``
            from (beside the store's own rule, under which the distance is recorded).
    """
    data = store.scene(scene_id)
    grid, house = data.grid, data.house
    storeys = [storey] if storey is not None else list(rng.permutation(house.num_storeys))
    for s in storeys:
        s = int(s)
        present = [g for g, c in enumerate(GOAL_CATEGORIES) if c in house.categories_on_storey(s)]
        w = np.array([goal_weights[g] for g in present], float)
        for _ in range(len(present)):
            if w.sum() <= 0:
                break
            g = int(rng.choice(present, p=w / w.sum()))
            w[present.index(g)] = 0.0
            field = store.goal_field(scene_id, g, s)[s]
            floor_z = house.storeys[s][0]
            ok = grid.navigable[s] & np.isfinite(field) & (field >= min_distance) & (
                field <= max_distance) & (np.abs(grid.height[s] - floor_z) < 1e-3)
            for rule in rules:
                ok &= store.goal_field(scene_id, g, s, rule)[s] >= min_distance
            jj, ii = np.nonzero(ok)
            if jj.size == 0:
                continue
            k = int(rng.integers(jj.size))
            x = grid.origin[0] + (ii[k] + 0.5) * grid.resolution
            y = grid.origin[1] + (jj[k] + 0.5) * grid.resolution
            yaw = float(rng.uniform(-np.pi, np.pi))
            return Episode(episode_id, scene_id, (round(float(x), 4), round(float(y), 4),
                                                  float(floor_z)), yaw,
                           CATEGORIES[GOAL_CATEGORIES[g]], s, float(field[jj[k], ii[k]]))
    return None


def start_distance(store: SceneStore, ep: Episode) -> float:
    """Return the geodesic metres from ``ep``'s start cell to its success region under
    the store's success rule (inf where there is no path).

    >>> src = EpisodeSource("val_mini")
    >>> ep = src.episodes[0]
    >>> start_distance(src.store, ep) == ep.geodesic_distance
    True
    """
    row, col = store.scene(ep.scene_id).grid.cell_of(*ep.start_position[:2])
    return float(store.goal_field(ep.scene_id, ep.goal, ep.floor_id)[ep.floor_id, row, col])


def episode_problem(store: SceneStore, ep: Episode) -> str | None:
    """Return why episode ``ep`` cannot be run in its scene, or None if it can: a storey
    the house lacks, a goal category absent from that storey, a start off its navigable
    floor, no path from the start to the success region, or a start inside the region
    (under the store's success rule).

    >>> src = EpisodeSource("val_mini")
    >>> ep = src.episodes[0]
    >>> episode_problem(src.store, ep) is None
    True
    >>> import dataclasses
    >>> episode_problem(src.store, dataclasses.replace(ep, start_position=(-50.0, 0.0, 0.0)))
    'start_position=(-50.0, 0.0, 0.0) is not on navigable floor of floor_id=0'
    """
    data = store.scene(ep.scene_id)
    house, grid = data.house, data.grid
    if ep.floor_id >= house.num_storeys:
        return f"floor_id={ep.floor_id} but {ep.scene_id} has {house.num_storeys} storeys"
    if GOAL_CATEGORIES[ep.goal] not in house.categories_on_storey(ep.floor_id):
        return (f"object_category={ep.object_category!r} has no instance on floor_id="
                f"{ep.floor_id} of {ep.scene_id}")
    x, y, z = ep.start_position
    row, col = grid.cell_of(x, y)
    gy, gx = grid.navigable.shape[1:]
    if not (0 <= row < gy and 0 <= col < gx and grid.navigable[ep.floor_id, row, col]
            and abs(float(grid.height[ep.floor_id, row, col]) - z) <= 0.05):
        return (f"start_position={ep.start_position} is not on navigable floor of "
                f"floor_id={ep.floor_id}")
    distance = start_distance(store, ep)
    if not np.isfinite(distance):
        return f"no path from start_position={ep.start_position} to a {ep.object_category}"
    if distance == 0:
        return (f"start_position={ep.start_position} is inside the success region of the "
                f"{ep.object_category} (success_rule={store.success_rule!r})")
    return None


class EpisodeSource:
    """Hands out episodes: a frozen split in :func:`interleaved_order` (cycling), or
    sampled on the fly.

    ``sample=True`` (the default for ``train``) draws episodes with
    :func:`sample_episode` from the split's scenes, seeded by ``seed``; ``num_scenes``
    keeps only the first ``num_scenes`` of them (training on a small set of houses).

    Args:
        split: name of a shipped split (``"train"``, ``"val"``, ``"val_mini"``,
            ``"multifloor_val"``) or the path of an episode file (``*.json.gz``, whose
            episodes are all checked with :func:`episode_problem` first); with
            ``episodes`` given, only a name for them.
        store: scene cache used for sampling; default: a fresh :class:`SceneStore`.
            Where its success rule is not the split's, every episode's
            ``geodesic_distance`` is measured anew under the store's rule.
        seed: seed of the sampling generator (see :meth:`seed`).
        sample: True to sample episodes, False to hand out the split's in order;
            default: True only for ``split="train"``.
        episodes: episodes to hand out instead of loading ``split``.
        num_scenes: keep only the first ``num_scenes`` scenes (sorted ids) of the split;
            needs a sampled source.

    Examples:
        >>> src = EpisodeSource("val_mini")
        >>> index, ep = src.next()
        >>> index, ep.episode_id == src.episodes[0].episode_id
        (0, True)
        >>> src.start_at(7)
        >>> src.next()[0]
        7
    """

    def __init__(self, split: str = "val_mini", store: SceneStore | None = None, seed: int = 0,
                 sample: bool | None = None, episodes: list[Episode] | None = None,
                 num_scenes: int | None = None):
        self.store = store or SceneStore()
        loaded = load_split(split) if episodes is None else None
        self.split = split
        self.episodes = tuple(episodes) if episodes is not None else loaded.episodes
        if loaded and loaded.success_rule != self.store.success_rule:
            self.episodes = tuple(dataclasses.replace(
                e, geodesic_distance=start_distance(self.store, e)) for e in self.episodes)
        self.scenes = sorted(loaded.scenes) if loaded else sorted({e.scene_id for e in
                                                                    self.episodes})
        self.sample = (split == "train") if sample is None else sample
        if num_scenes is not None:
            if not self.sample or not 1 <= num_scenes <= len(self.scenes):
                raise ValueError(f"num_scenes={num_scenes}: must be in 1..{len(self.scenes)} "
                                 "and needs a sampled source (split='train' or sample=True)")
            self.scenes = self.scenes[:num_scenes]
        if not self.sample and not self.episodes:
            raise ValueError(f"split={split!r} has no episodes; use sample=True")
        if is_split_file(split):  # a user's file: every episode must be runnable
            for ep in self.episodes:
                problem = episode_problem(self.store, ep)
                if problem is not None:
                    raise ValueError(f"split={split!r}: episode {ep.episode_id!r} in "
                                     f"{ep.scene_id}: {problem}")
        self.skip: set[int] = set()  # split indices done by an earlier, resumed run
        self.order = interleaved_order(self.episodes)  # hand-out position -> split index
        self.seed(seed)

    def seed(self, seed: int) -> None:
        """Restart the source deterministically."""
        self.rng = np.random.default_rng(seed)
        self.counter = 0

    def start_at(self, index: int) -> None:
        """Make split episode ``index`` the next one handed out (then on in hand-out order)."""
        if not 0 <= index < len(self.episodes):
            raise ValueError(f"episode={index} is out of range for split={self.split!r} "
                             f"(0..{len(self.episodes) - 1})")
        self.counter = self.order.index(index)

    def __len__(self) -> int:
        return len(self.episodes)

    def next(self) -> tuple[int, Episode]:
        """Return (index, episode): the split's next episode, or a fresh sample."""
        i = self.counter
        self.counter += 1
        if not self.sample:
            n = len(self.episodes)
            if len(self.skip) >= n:
                raise ValueError(f"skip holds all {n} episodes of split={self.split!r}")
            while self.order[i % n] in self.skip:
                i = self.counter
                self.counter += 1
            index = self.order[i % n]
            return index, self.episodes[index]
        while True:
            sid = self.scenes[int(self.rng.integers(len(self.scenes)))]
            ep = sample_episode(self.store, sid, self.rng, f"{self.split}-{i}")
            if ep is not None:
                return i, ep
