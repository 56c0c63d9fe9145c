"""ObjectNav metrics from one run per episode, batched with torch.

Every metric is computed from an :class:`EpisodeTrace`, a padded ``(E, T+1)`` batch of
per-step geodesic distances and cumulative path lengths. Nothing loops over steps and,
apart from building a trace from ragged Python lists, nothing loops over episodes.

Two families of metrics are reported (all distances in metres):

* Fixed limit (the episode as run, at most ``max_steps`` actions): SR, SPL and DTS.
* Dynamic limit ("What Matters in RL-Based Methods for ObjectNav", appendix): the same
  metrics with each episode cut at ``L = alpha * (D / d + 360 / theta)`` steps, where ``D`` is
  the initial geodesic distance, ``d`` the forward step and ``theta`` the turn angle in
  degrees. An episode that needed more than ``floor(L)`` actions counts as a failure and its
  distance to the success region is read after step ``floor(L)``.

Example:
    >>> trace = EpisodeTrace.from_sequences(
    ...     distance=[[2.0, 1.0, 0.0, 0.0], [1.5, 1.3]],
    ...     path_length=[[0.0, 1.0, 2.0, 2.0], [0.0, 0.25]],
    ...     success=[True, False],
    ... )
    >>> summary = summarize(episode_metrics(trace))
    >>> summary["SR"], summary["SPL"], round(summary["DTS"], 4), summary["episodes"]
    (0.5, 0.5, 0.65, 2)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import torch

__all__ = [
    "EpisodeTrace",
    "dynamic_step_limit",
    "episode_metrics",
    "spl",
    "summarize",
    "METRIC_NAMES",
]

#: Per-episode key -> summary key, in the order :func:`summarize` reports them.
METRIC_NAMES: dict[str, str] = {
    "success": "SR",
    "spl": "SPL",
    "dts": "DTS",
    "d_success": "D-SR",
    "d_spl": "D-SPL",
    "d_dts": "D-DTS",
}

# floor(L) is taken after adding this many ulps (of D's dtype, relative to L), so that a limit
# which is an integer in exact arithmetic is not lost to round-off: D = 2.1 m stored as float32
# gives L = 101.99999, and 0.3 / 0.1 = 2.9999999999999996 in float64.
_FLOOR_SLACK_ULPS = 4

_Z_95 = 1.96


# --------------------------------------------------------------------------- validation


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
    return value


def _check_turn_angle(value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and 0 < value <= 360):
        raise ValueError(f"turn_angle_deg: must be in (0, 360] degrees, got {value!r}")
    return value


def _check_max_steps(value: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"max_steps: must be an int >= 1, got {value!r}")
    return value


def _check_tensor(name: str, value: object) -> torch.Tensor:
    if not isinstance(value, torch.Tensor):
        raise ValueError(f"{name}: expected a torch.Tensor, got {type(value).__name__}")
    return value


def _first_bad(mask: torch.Tensor) -> str:
    """Human-readable position of the first True entry of ``mask``."""
    pos = [int(i) for i in mask.nonzero()[0]]
    return f"episode {pos[0]}" + (f", step {pos[1]}" if len(pos) > 1 else "")


def _check_values(name: str, value: torch.Tensor) -> None:
    """Finite and non-negative."""
    if torch.isnan(value).any():
        raise ValueError(f"{name}: contains NaN (first at {_first_bad(torch.isnan(value))})")
    if torch.isinf(value).any():
        raise ValueError(f"{name}: contains inf (first at {_first_bad(torch.isinf(value))})")
    if (value < 0).any():
        raise ValueError(f"{name}: must be >= 0 (first negative at {_first_bad(value < 0)})")


# --------------------------------------------------------------------------- trace


@dataclass(frozen=True)
class EpisodeTrace:
    """One run per episode, padded to a common length ``T+1``.

    The constructor only validates (it raises ``ValueError`` naming the bad field); use
    :meth:`from_sequences` to build a trace from ragged per-episode lists.

    Attributes:
        distance: ``(E, T+1)`` float. Geodesic distance to the success region after step
            ``t``; index 0 is the start, before any action. Padded after the episode's end
            by repeating the last value.
        path_length: ``(E, T+1)`` float. Cumulative path length after step ``t`` (index 0 is
            0), padded the same way.
        num_steps: ``(E,)`` int64. Number of actions taken, stop included; the episode ended
            after step ``num_steps``, so ``0 <= num_steps <= T``.
        success: ``(E,)`` bool. The agent called stop inside the success region at its
            last step.
        geodesic_start: ``(E,)`` float. Initial geodesic distance ``D``, the SPL reference
            length ``l``.

    Examples:
        >>> trace = EpisodeTrace(
        ...     distance=torch.tensor([[2.0, 1.0, 1.0]]),
        ...     path_length=torch.tensor([[0.0, 1.0, 1.0]]),
        ...     num_steps=torch.tensor([1]),
        ...     success=torch.tensor([False]),
        ...     geodesic_start=torch.tensor([2.0]),
        ... )
        >>> trace.num_episodes, trace.padded_steps
        (1, 2)
    """

    distance: torch.Tensor
    path_length: torch.Tensor
    num_steps: torch.Tensor
    success: torch.Tensor
    geodesic_start: torch.Tensor

    def __post_init__(self) -> None:
        distance = _check_tensor("distance", self.distance)
        path_length = _check_tensor("path_length", self.path_length)
        num_steps = _check_tensor("num_steps", self.num_steps)
        success = _check_tensor("success", self.success)
        geodesic_start = _check_tensor("geodesic_start", self.geodesic_start)

        if distance.dim() != 2 or distance.shape[1] < 1:
            raise ValueError(
                f"distance: expected shape (E, T+1) with T+1 >= 1, got {tuple(distance.shape)}"
            )
        num_eps, width = distance.shape
        for name, value in (("distance", distance), ("path_length", path_length)):
            if not value.is_floating_point():
                raise ValueError(f"{name}: expected a floating dtype, got {value.dtype}")
        if path_length.shape != distance.shape:
            raise ValueError(
                f"path_length: expected shape (E, T+1) = {tuple(distance.shape)} like distance, "
                f"got {tuple(path_length.shape)}"
            )
        for name, value in (
            ("num_steps", num_steps),
            ("success", success),
            ("geodesic_start", geodesic_start),
        ):
            if value.shape != (num_eps,):
                raise ValueError(
                    f"{name}: expected shape (E,) = ({num_eps},), got {tuple(value.shape)}"
                )
        if num_steps.dtype != torch.int64:
            raise ValueError(f"num_steps: expected dtype torch.int64, got {num_steps.dtype}")
        if success.dtype != torch.bool:
            raise ValueError(f"success: expected dtype torch.bool, got {success.dtype}")
        if not geodesic_start.is_floating_point():
            raise ValueError(
                f"geodesic_start: expected a floating dtype, got {geodesic_start.dtype}"
            )
        for name, value in (
            ("path_length", path_length),
            ("num_steps", num_steps),
            ("success", success),
            ("geodesic_start", geodesic_start),
        ):
            if value.device != distance.device:
                raise ValueError(
                    f"{name}: expected device {distance.device} like distance, got {value.device}"
                )

        _check_values("distance", distance)
        _check_values("path_length", path_length)
        _check_values("geodesic_start", geodesic_start)
        if (num_steps < 0).any():
            raise ValueError(
                f"num_steps: must be >= 0 (first negative at {_first_bad(num_steps < 0)})"
            )
        too_long = num_steps > width - 1
        if too_long.any():
            i = int(too_long.nonzero()[0, 0])
            raise ValueError(
                f"num_steps: episode {i} has num_steps={int(num_steps[i])}, beyond the padded "
                f"length T+1={width} (at most T={width - 1} steps fit)"
            )
        no_stop = success & (num_steps == 0)
        if no_stop.any():
            raise ValueError(
                f"success: {_first_bad(no_stop)} is marked successful with num_steps=0, but "
                "stop counts as an action"
            )

    @property
    def num_episodes(self) -> int:
        """Number of episodes ``E``."""
        return self.distance.shape[0]

    @property
    def padded_steps(self) -> int:
        """Padded number of steps ``T`` (the tensors hold ``T+1`` entries per episode)."""
        return self.distance.shape[1] - 1

    @classmethod
    def from_sequences(
        cls,
        distance: Sequence[Sequence[float] | torch.Tensor],
        path_length: Sequence[Sequence[float] | torch.Tensor],
        success: Sequence[bool] | torch.Tensor,
        geodesic_start: Sequence[float] | torch.Tensor | None = None,
        *,
        dtype: torch.dtype = torch.float32,
        device: torch.device | str | None = None,
    ) -> EpisodeTrace:
        """Build a trace from ragged per-episode 1-D sequences, padding each by its last value.

        Episode ``i`` has ``len(distance[i]) - 1`` steps (entry 0 is the start);
        ``path_length[i]`` must have the same length. ``geodesic_start`` defaults to each
        episode's first distance.

        Example:
            >>> trace = EpisodeTrace.from_sequences(
            ...     distance=[[2.0, 1.5], [2.0, 1.75, 1.5, 1.25]],
            ...     path_length=[[0.0, 0.5], [0.0, 0.25, 0.5, 0.75]],
            ...     success=[False, False],
            ... )
            >>> trace.distance
            tensor([[2.0000, 1.5000, 1.5000, 1.5000],
                    [2.0000, 1.7500, 1.5000, 1.2500]])
            >>> trace.num_steps
            tensor([1, 3])
        """
        if len(distance) != len(path_length):
            raise ValueError(
                f"path_length: expected {len(distance)} episodes like distance, "
                f"got {len(path_length)}"
            )
        if len(distance) == 0:
            raise ValueError("distance: expected at least one episode, got none")

        def to_1d(name: str, i: int, seq: Sequence[float] | torch.Tensor) -> torch.Tensor:
            t = torch.as_tensor(seq, dtype=dtype, device=device)
            if t.dim() != 1 or t.numel() == 0:
                raise ValueError(
                    f"{name}: episode {i} must be a non-empty 1-D sequence, "
                    f"got shape {tuple(t.shape)}"
                )
            return t

        dists = [to_1d("distance", i, s) for i, s in enumerate(distance)]
        paths = [to_1d("path_length", i, s) for i, s in enumerate(path_length)]
        for i, (d, p) in enumerate(zip(dists, paths, strict=True)):
            if d.numel() != p.numel():
                raise ValueError(
                    f"path_length: episode {i} has {p.numel()} entries but distance has {d.numel()}"
                )

        lengths = torch.tensor([d.numel() for d in dists], device=device)
        width = int(lengths.max())
        # Index (i, t) -> min(t, len_i - 1): padding repeats each episode's last value.
        idx = torch.arange(width, device=device).unsqueeze(0).clamp(max=lengths.unsqueeze(1) - 1)

        def pad(seqs: list[torch.Tensor]) -> torch.Tensor:
            padded = torch.nn.utils.rnn.pad_sequence(seqs, batch_first=True)
            return padded.gather(1, idx)

        dist_t = pad(dists)
        if geodesic_start is None:
            geo_t = dist_t[:, 0].clone()
        else:
            geo_t = torch.as_tensor(geodesic_start, dtype=dtype, device=device)
        return cls(
            distance=dist_t,
            path_length=pad(paths),
            num_steps=(lengths - 1).to(torch.int64),
            success=torch.as_tensor(success, dtype=torch.bool, device=device),
            geodesic_start=geo_t,
        )


# --------------------------------------------------------------------------- metrics


def dynamic_step_limit(
    geodesic_start: torch.Tensor | float,
    alpha: float = 5.0,
    forward_step: float = 0.25,
    turn_angle_deg: float = 30.0,
    max_steps: int = 500,
) -> torch.Tensor:
    """Dynamic step limit ``min(floor(alpha * (D / d + 360 / theta)), max_steps)`` as int64.

    ``D`` is ``geodesic_start`` (metres), ``d`` the forward step (metres) and ``theta`` the
    turn angle (degrees). The bound is computed in float64; a bound within a few ulps (of
    ``geodesic_start``'s dtype) below an integer is rounded up to it, so ``D = 2.1`` stored as
    float32 still gives 102 rather than 101.

    Example:
        >>> dynamic_step_limit(torch.tensor([2.0, 5.0, 100.0]))
        tensor([100, 160, 500])
        >>> dynamic_step_limit(2.0, alpha=2.0)
        tensor(40)
    """
    alpha = _check_positive("alpha", alpha)
    forward_step = _check_positive("forward_step", forward_step)
    turn_angle_deg = _check_turn_angle(turn_angle_deg)
    max_steps = _check_max_steps(max_steps)
    if isinstance(geodesic_start, torch.Tensor) and geodesic_start.is_floating_point():
        eps = torch.finfo(geodesic_start.dtype).eps
        geo = geodesic_start.to(torch.float64)
    else:
        eps = torch.finfo(torch.float64).eps
        geo = torch.as_tensor(geodesic_start, dtype=torch.float64)
    if torch.isnan(geo).any() or (geo < 0).any():
        raise ValueError("geodesic_start: must be >= 0 and not NaN")
    bound = alpha * (geo / forward_step + 360.0 / turn_angle_deg)
    slack = _FLOOR_SLACK_ULPS * eps * bound.clamp(min=1.0)
    bound = torch.floor(bound + slack).clamp(max=max_steps)
    return bound.to(torch.int64)


SPL_DISTANCES = ("region", "object")


def spl_extra(spl_distance: str, success_distance: float = 1.0) -> float:
    """Return the metres SPL's reference length adds to the start-to-region distance:
    0 for ``"region"`` (torchnav's default: the shortest path to where stopping
    succeeds), ``success_distance`` for ``"object"`` (SemExp's code: the start-to-object
    distance, taken as the region distance plus the success distance).

    >>> spl_extra("region"), spl_extra("object")
    (0.0, 1.0)
    """
    if spl_distance not in SPL_DISTANCES:
        raise ValueError(f"spl_distance={spl_distance!r} is unknown; allowed: "
                         f"{list(SPL_DISTANCES)}")
    return float(success_distance) if spl_distance == "object" else 0.0


def _cut_at(trace: EpisodeTrace, limit: torch.Tensor,
            extra: float = 0.0) -> dict[str, torch.Tensor]:
    """Success, SPL and DTS with each episode cut after ``limit`` (E,) steps."""
    over = trace.num_steps > limit
    # When over, limit < num_steps <= T, so both choices index inside the padded trace.
    last = torch.where(over, limit, trace.num_steps).unsqueeze(1)
    dist = trace.distance.gather(1, last).squeeze(1)
    path = trace.path_length.gather(1, last).squeeze(1)
    success = trace.success & ~over
    return {"success": success, "spl": spl(success, trace.geodesic_start + extra, path),
            "dts": dist}


def spl(success: torch.Tensor, shortest: torch.Tensor, path: torch.Tensor) -> torch.Tensor:
    """Return per-episode SPL ``S * l / max(p, l)`` (E,) of success ``S``, shortest
    distance ``l`` and path length ``p``; ``l = p = 0`` (a start inside the success
    region) counts as efficient.

    >>> spl(torch.tensor([True, True, False]), torch.tensor([2.0, 0.0, 1.0]),
    ...     torch.tensor([4.0, 0.0, 1.0])).tolist()
    [0.5, 1.0, 0.0]
    """
    dtype = torch.promote_types(path.dtype, shortest.dtype)
    ref = shortest.to(dtype)
    denom = torch.maximum(path.to(dtype), ref)
    ratio = torch.where(denom > 0, ref / denom.clamp(min=torch.finfo(dtype).tiny), 1.0)
    return torch.where(success, ratio, torch.zeros_like(ratio))


def episode_metrics(
    trace: EpisodeTrace,
    alpha: float = 5.0,
    forward_step: float = 0.25,
    turn_angle_deg: float = 30.0,
    max_steps: int = 500,
    spl_extra: float = 0.0,
) -> dict[str, torch.Tensor]:
    """Per-episode fixed- and dynamic-limit metrics, each an ``(E,)`` tensor.

    Keys: ``success`` (bool), ``spl``, ``dts`` (fixed limit: the episode as run, cut at
    ``max_steps`` if it ran longer), ``d_success`` (bool), ``d_spl``, ``d_dts`` (cut at the
    dynamic limit) and ``dynamic_limit`` (int64, see :func:`dynamic_step_limit`).

    SPL is ``S * l / max(p, l)`` with ``p`` the path length at the last counted step and
    ``l = geodesic_start + spl_extra`` (see :func:`spl_extra`; the dynamic limit always
    uses ``geodesic_start``). DTS is the distance after the last counted step. An episode
    longer than its limit is a failure (SPL 0) whose DTS is the distance after the limit.

    Example:
        >>> # D = 2 m, 8 forward steps of 0.25 m, then stop (9 actions).
        >>> dist = [2.0 - 0.25 * k for k in range(9)] + [0.0]
        >>> path = [0.25 * k for k in range(9)] + [2.0]
        >>> trace = EpisodeTrace.from_sequences([dist], [path], success=[True])
        >>> m = episode_metrics(trace)
        >>> m["success"], m["spl"], m["dts"], m["dynamic_limit"]
        (tensor([True]), tensor([1.]), tensor([0.]), tensor([100]))
        >>> episode_metrics(trace, alpha=0.4)["d_success"]  # limit floor(0.4 * 20) = 8 < 9
        tensor([False])
    """
    if not isinstance(trace, EpisodeTrace):
        raise ValueError(f"trace: expected an EpisodeTrace, got {type(trace).__name__}")
    max_steps = _check_max_steps(max_steps)
    limit = dynamic_step_limit(trace.geodesic_start, alpha, forward_step, turn_angle_deg, max_steps)
    limit = limit.to(trace.num_steps.device)
    if not (isinstance(spl_extra, (int, float)) and math.isfinite(spl_extra)
            and spl_extra >= 0):
        raise ValueError(f"spl_extra={spl_extra!r} must be a finite number >= 0")
    fixed = _cut_at(trace, torch.full_like(trace.num_steps, max_steps), spl_extra)
    dynamic = _cut_at(trace, limit, spl_extra)
    out = dict(fixed)
    out.update({f"d_{k}": v for k, v in dynamic.items()})
    out["dynamic_limit"] = limit
    return out


def summarize(per_episode: dict[str, torch.Tensor]) -> dict[str, float]:
    """Means over episodes with 95% normal-approximation confidence half-widths.

    For each of SR, SPL, DTS, D-SR, D-SPL, D-DTS it reports the mean and, under ``"<name>_ci"``,
    ``1.96 * std / sqrt(n)`` with the sample std (ddof=1; 0 when ``n == 1``). ``"episodes"``
    is ``n``. Rates are fractions in [0, 1], distances in metres.

    Example:
        >>> per_ep = {
        ...     "success": torch.tensor([True, False]), "spl": torch.tensor([0.5, 0.0]),
        ...     "dts": torch.tensor([0.0, 1.0]), "d_success": torch.tensor([False, False]),
        ...     "d_spl": torch.tensor([0.0, 0.0]), "d_dts": torch.tensor([0.5, 1.0]),
        ... }
        >>> s = summarize(per_ep)
        >>> s["SR"], round(s["SR_ci"], 4), s["D-DTS"], s["episodes"]
        (0.5, 0.98, 0.75, 2)
    """
    missing = [k for k in METRIC_NAMES if k not in per_episode]
    if missing:
        raise ValueError(f"per_episode: missing keys {missing}")
    values = {k: torch.as_tensor(per_episode[k]).to(torch.float64) for k in METRIC_NAMES}
    n = values["success"].numel()
    if n == 0:
        raise ValueError("per_episode: no episodes to summarize")
    for key, value in values.items():
        if value.shape != (n,):
            raise ValueError(f"{key}: expected shape ({n},) like success, got {tuple(value.shape)}")

    out: dict[str, float] = {}
    for key, name in METRIC_NAMES.items():
        value = values[key]
        out[name] = float(value.mean())
        std = float(value.std(correction=1)) if n > 1 else 0.0
        out[f"{name}_ci"] = _Z_95 * std / math.sqrt(n)
    out["episodes"] = n
    return out
