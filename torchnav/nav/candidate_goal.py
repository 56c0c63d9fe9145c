"""``CandidateGoal``: a discrete action (``goal_index``) -> the long-term ``goal`` it names.

Two kinds of candidates: a fixed list of (row, col) fractions of the local map (the
study's discrete action space; SemExp-style map corners by default), or the per-step
``frontier_goals`` that :class:`~torchnav.policy.frontier_candidates.FrontierCandidates`
writes (the frontier action space). An inverse transform: put it after
``GoalToWorld`` so it runs first on the way down.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from torchrl.data import Categorical, Composite
from torchrl.envs.transforms import Transform

from torchnav import keys


def corner_candidates(margin: float = 0.05) -> list[tuple[float, float]]:
    """Return the four local-map corners, ``margin`` inside the edge, as (row, col)."""
    lo, hi = margin, 1.0 - margin
    return [(lo, lo), (lo, hi), (hi, lo), (hi, hi)]


class CandidateGoal(Transform):
    """Inverse transform ``goal_index`` -> ``goal``; see the module doc.

    Args:
        candidates: either the K fixed goals, a (K, 2) sequence of (row, col) fractions of
            the local map, each in [0, 1] (e.g. :func:`corner_candidates`); or an int K >= 1
            to pick among the K per-step ``frontier_goals`` (B, K, 2) of the tensordict.
            ``goal_index`` becomes a ``Categorical(K)`` action; an index outside 0..K-1,
            a fractional or a NaN one is refused.

    Examples:
        >>> import torch
        >>> from tensordict import TensorDict
        >>> t = CandidateGoal(corner_candidates())
        >>> t.inv(TensorDict({"goal_index": torch.tensor([0, 3])}, [2]))["goal"].tolist()
        [[0.05000000074505806, 0.05000000074505806], [0.949999988079071, 0.949999988079071]]
        >>> frontier = CandidateGoal(2)  # the frontier action space: per-env candidates
        >>> td = TensorDict({"goal_index": torch.tensor([1]),
        ...                  "frontier_goals": torch.tensor([[[0.1, 0.2], [0.7, 0.4]]])}, [1])
        >>> frontier.inv(td)["goal"].tolist()
        [[0.699999988079071, 0.4000000059604645]]
    """

    def __init__(self, candidates: Sequence[Sequence[float]] | int):
        super().__init__(in_keys_inv=[keys.GOAL_INDEX], out_keys_inv=[keys.GOAL])
        if isinstance(candidates, int):
            if candidates < 1:
                raise ValueError(f"num_candidates={candidates} must be >= 1")
            self.fixed, self.k = None, candidates
        else:
            fixed = torch.as_tensor(candidates, dtype=torch.float32)
            if fixed.dim() != 2 or fixed.shape[1] != 2 or not len(fixed) or not bool(
                    ((fixed >= 0) & (fixed <= 1)).all()):
                raise ValueError(f"candidates={candidates!r}: need a non-empty list of "
                                 "(row, col) pairs, each in [0, 1]")
            self.register_buffer("fixed", fixed)
            self.k = len(fixed)

    def _inv_call(self, td: TensorDictBase) -> TensorDictBase:
        raw = td[keys.GOAL_INDEX].reshape(-1)
        if raw.is_floating_point() and not bool((raw == raw.round()).all()):  # NaN too
            raise ValueError(f"goal_index={raw.tolist()}: each must be an integer in "
                             f"0..{self.k - 1}, not a fraction or NaN")
        index = raw.long()
        if bool(((index < 0) | (index >= self.k)).any()):
            raise ValueError(f"goal_index={index.tolist()}: each must be in 0..{self.k - 1}")
        if self.fixed is not None:
            goal = self.fixed.to(index.device)[index]
        else:
            goal = td[keys.FRONTIER_GOALS][torch.arange(index.shape[0]), index]
        return td.set(keys.GOAL, goal)

    def transform_input_spec(self, input_spec: Composite) -> Composite:
        input_spec = input_spec.clone()
        actions = input_spec["full_action_spec"]
        del actions[keys.GOAL]
        actions[keys.GOAL_INDEX] = Categorical(self.k, input_spec.shape,
                                               device=input_spec.device)
        return input_spec
