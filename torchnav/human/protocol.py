"""The fixed conditions of one human-baseline study, stored beside its results.

A :class:`Protocol` names the evaluation split and the ordered episode subset, the
practice source and the practice required before the evaluation, the camera resolution
and the step limit. It is written to
``<results>/protocol.json`` on the first start; a later start with different
conditions is refused (as the agents' results store refuses another config), so all
participants of a study play the same episodes under the same conditions.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from torchnav.human.participants import atomic_write_json

__all__ = ["Protocol", "play_order"]


def play_order(indices: list[int], seed: int = 0) -> tuple[int, ...]:
    """Seeded shuffle of the subset, so consecutive episodes rarely share a house.

    >>> play_order([0, 1, 2, 3], seed=0)
    (2, 0, 1, 3)
    """
    perm = np.random.default_rng(seed).permutation(len(indices))
    return tuple(int(indices[i]) for i in perm)


@dataclass(frozen=True)
class Protocol:
    """Conditions shared by every participant (see the module doc).

    Args:
        split: the evaluation split.
        episodes: indices into ``split`` of the evaluation subset, in play order
            (non-empty, no repeats).
        practice_split: split the practice episodes are sampled from.
        practice_episodes: number of practice episodes offered (>= 0).
        practice_min: practice episodes a participant finishes before the evaluation
            opens (0..``practice_episodes``).
        practice_seed: seed of the practice sampling (the same episodes for everyone).
        width: camera image width in pixels.
        height: camera image height in pixels.
        max_steps: the step limit of every episode (>= 1).
        reference: how the subset was chosen (free-form, stored with the protocol).

    Examples:
        >>> import tempfile
        >>> root = tempfile.mkdtemp()
        >>> p = Protocol(split="val_mini", episodes=(3, 1, 2))
        >>> p.save_or_check(root) == p
        True
        >>> Protocol(split="val_mini", episodes=(3, 1)).save_or_check(root)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: protocol: ... (episodes: [3, 1, 2] stored, [3, 1] now); use another ...
    """

    split: str = "val"
    episodes: tuple[int, ...] = ()  # split indices, in play order
    practice_split: str = "train"
    practice_episodes: int = 5
    practice_min: int = 3
    practice_seed: int = 0
    width: int = 160
    height: int = 120
    max_steps: int = 500
    reference: dict = field(default_factory=dict)  # how the subset was chosen

    def __post_init__(self) -> None:
        if not self.episodes:
            raise ValueError("episodes: the evaluation subset is empty")
        if len(set(self.episodes)) != len(self.episodes):
            raise ValueError("episodes: the evaluation subset repeats an episode")
        if self.practice_episodes < 0 or self.max_steps < 1:
            raise ValueError(f"practice_episodes={self.practice_episodes} must be >= 0 and "
                             f"max_steps={self.max_steps} >= 1")
        if not 0 <= self.practice_min <= self.practice_episodes:
            raise ValueError(f"practice_min={self.practice_min}: must be in 0..practice_episodes"
                             f" ({self.practice_episodes})")

    def to_json(self) -> dict:
        d = asdict(self)
        d["episodes"] = list(self.episodes)
        return d

    @classmethod
    def from_json(cls, data: dict) -> Protocol:
        """The protocol of a stored ``protocol.json`` (one from before ``practice_min``
        existed asked for no practice)."""
        if not isinstance(data, dict) or "episodes" not in data:
            raise ValueError("protocol: expected an object with 'episodes'")
        unknown = sorted(set(data) - set(cls.__dataclass_fields__))
        if unknown:
            raise ValueError(f"protocol: unknown fields {unknown}; allowed: "
                             f"{sorted(cls.__dataclass_fields__)}")
        return cls(**{"practice_min": 0, **data, "episodes": tuple(data["episodes"])})

    @classmethod
    def load(cls, root: str | Path) -> Protocol:
        """The protocol stored under ``root``; a missing or damaged file raises ``ValueError``."""
        path = Path(root) / "protocol.json"
        if not path.exists():
            raise ValueError(f"{path}: no protocol here; is {root} a human-baseline results "
                             "folder (recipes/human_baseline.py serve --results)?")
        try:
            return cls.from_json(json.loads(path.read_text()))
        except (json.JSONDecodeError, UnicodeDecodeError, TypeError, ValueError) as e:
            raise ValueError(f"{path}: damaged protocol ({e})") from None

    def save_or_check(self, root: str | Path) -> Protocol:
        """Write ``protocol.json`` under ``root``, or check it matches the stored one."""
        root = Path(root)
        root.mkdir(parents=True, exist_ok=True)
        path = root / "protocol.json"
        if path.exists():
            stored = Protocol.load(root).to_json()
            now = self.to_json()
            diff = [f"{k}: {stored.get(k)!r} stored, {now.get(k)!r} now"
                    for k in sorted(set(stored) | set(now)) if stored.get(k) != now.get(k)]
            if diff:
                raise ValueError(f"protocol: {path} holds a study with other conditions ("
                                 + "; ".join(diff) + "); use another results folder")
            return self
        atomic_write_json(path, self.to_json())
        return self
