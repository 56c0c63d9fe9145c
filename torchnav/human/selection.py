"""Evaluation subset of a split on which a reference policy keeps its success rate.

The study's protocol: people play a subset of ``val``, chosen so that a reference
policy's SR on the subset is within 2 points of its SR on the whole split. The
selection is stratified by outcome: ``round(size * SR)`` of the reference's successes
and the rest of its failures, each drawn evenly across groups (e.g. houses) in a
seeded order, so the same inputs always give the same subset.

>>> success = {i: i % 4 != 0 for i in range(100)}          # SR 0.75
>>> subset = select_subset(success, 20)
>>> len(subset), subset_success_rate(success, subset)
(20, 0.75)
>>> subset == select_subset(success, 20)
True
"""

from __future__ import annotations

import json
import math
from collections.abc import Hashable, Mapping
from pathlib import Path

import numpy as np

__all__ = ["load_reference", "select_subset", "subset_success_rate"]


def subset_success_rate(success: Mapping[int, bool], subset: list[int]) -> float:
    """Mean success of the reference run over ``subset``.

    >>> subset_success_rate({0: True, 1: False, 2: True}, [0, 1])
    0.5
    """
    return sum(bool(success[i]) for i in subset) / len(subset)


def _spread(items: list[int], groups: Mapping[int, Hashable] | None,
            rng: np.random.Generator) -> list[int]:
    """Order ``items`` so that every prefix draws from each group in proportion to its size."""
    by_group: dict[Hashable, list[int]] = {}
    for i in sorted(items):
        by_group.setdefault(groups[i] if groups is not None else 0, []).append(i)
    keyed = []
    for g_rank, g in enumerate(sorted(by_group, key=str)):
        members = by_group[g]
        order = rng.permutation(len(members))
        for r, j in enumerate(order):
            # systematic sampling: the r-th member of a group of n sits at (r + 0.5) / n
            keyed.append(((r + 0.5) / len(members), g_rank, members[int(j)]))
    return [i for *_, i in sorted(keyed)]


def select_subset(success: Mapping[int, bool], size: int, *,
                  groups: Mapping[int, Hashable] | None = None, seed: int = 0,
                  tolerance: float = 0.02) -> list[int]:
    """Return ``size`` sorted episode indices whose reference SR is within ``tolerance``.

    Args:
        success: per-episode success of the reference run, by episode index.
        size: number of episodes in the subset (``1 <= size <= len(success)``).
        groups: optional group of each episode (e.g. its scene id); each outcome
            stratum is spread over the groups in proportion to their sizes.
        seed: seed of the order inside each group.
        tolerance: largest allowed ``|SR(subset) - SR(split)|``; a ``size`` too small to
            meet it (the subset SR moves in steps of ``1 / size``) raises ``ValueError``.

    >>> success = {i: i < 3 for i in range(10)}              # SR 0.3
    >>> select_subset(success, 5, tolerance=0.2)
    [0, 2, 5, 7, 8]
    >>> select_subset(success, 5)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: size=5: the closest subset SR is 0.400 against 0.300 on the split, ...
    """
    n = len(success)
    if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= n:
        raise ValueError(f"size={size!r}: must be an int in 1..{n} (the reference's episodes)")
    if not 0 <= tolerance < 1:
        raise ValueError(f"tolerance={tolerance!r}: must be in [0, 1)")
    if groups is not None:
        missing = sorted(set(success) - set(groups))
        if missing:
            raise ValueError(f"groups: no group for episodes {missing[:5]}")
    wins = sorted(i for i, s in success.items() if bool(s))
    losses = sorted(i for i, s in success.items() if not bool(s))
    rate = len(wins) / n
    def closest(m: int) -> int:  # successes in a subset of m: <= len(wins), m - k <= losses
        return math.floor(m * rate + 0.5)

    def fits(m: int) -> bool:  # 16/25 - 0.62 is 0.02000000000000002
        return abs(closest(m) / m - rate) <= tolerance + 1e-12

    k = closest(size)
    if not fits(size):
        near = sorted((m for m in range(1, n + 1) if fits(m)), key=lambda m: abs(m - size))
        raise ValueError(f"size={size}: the closest subset SR is {k / size:.3f} against "
                         f"{rate:.3f} on the split, more than tolerance={tolerance} apart; "
                         f"sizes that fit nearby: {sorted(near[:4])}")
    rng = np.random.default_rng(seed)
    chosen = _spread(wins, groups, rng)[:k] + _spread(losses, groups, rng)[: size - k]
    return sorted(chosen)


def load_reference(path: str | Path) -> tuple[dict[int, bool], dict[int, str]]:
    """Read a reference run's ``episodes.jsonl`` (as ``recipes/evaluate.py`` writes it).

    Returns per-episode success (``success >= 0.5``) and scene id (``""`` when absent),
    both keyed by ``episode_index``. A torn last line (a killed run) is ignored.

    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "episodes.jsonl")
    >>> _ = open(p, "w").write('{"episode_index": 0, "success": 1.0, "scene_id": "a"}\\n'
    ...                        '{"episode_index": 1, "success": 0.0, "scene_id": "b"}\\n{"epi')
    >>> load_reference(p)
    ({0: True, 1: False}, {0: 'a', 1: 'b'})
    """
    success: dict[int, bool] = {}
    scenes: dict[int, str] = {}
    lines = Path(path).read_text().splitlines(keepends=True)
    for n, line in enumerate(lines):
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            if n == len(lines) - 1:
                break
            raise ValueError(f"{path}: line {n + 1} is not JSON") from None
        index = int(rec["episode_index"])
        success.setdefault(index, float(rec["success"]) >= 0.5)
        scenes.setdefault(index, str(rec.get("scene_id", "")))
    if not success:
        raise ValueError(f"{path}: no episodes")
    return success, scenes
