"""Hand-computed checks for torchnav.eval.metrics."""

from __future__ import annotations

import doctest
import math

import pytest
import torch

from torchnav.eval import metrics
from torchnav.eval.metrics import (
    EpisodeTrace,
    dynamic_step_limit,
    episode_metrics,
    summarize,
)

# ----------------------------------------------------------------------------- helpers


def straight_success() -> tuple[list[float], list[float]]:
    """D = 2.0 m: 8 forward steps of 0.25 m then stop (9 actions), p = 2.0 m."""
    dist = [2.0 - 0.25 * k for k in range(9)] + [0.0]
    path = [0.25 * k for k in range(9)] + [2.0]
    return dist, path


def long_success() -> tuple[list[float], list[float]]:
    """D = 2.0 m, success after 12 forward steps of 0.25 m plus stop: p = 3.0 m."""
    dist = [2.0, 2.0, 2.25, 2.5, 2.5, 2.25, 2.0, 1.75, 1.5, 1.0, 0.75, 0.5, 0.0, 0.0]
    path = [0.25 * k for k in range(13)] + [3.0]
    return dist, path


def failure_at_1_3() -> tuple[list[float], list[float]]:
    """D = 2.0 m, 4 actions, ends 1.3 m from the region (p = 0.75 m)."""
    return [2.0, 1.75, 1.5, 1.3, 1.3], [0.0, 0.25, 0.5, 0.75, 0.75]


def late_success(steps: int = 120) -> tuple[list[float], list[float]]:
    """D = 2.0 m, success at step ``steps``; distance after step t is 2 - 2 t / steps."""
    dist = [2.0 - 2.0 * t / steps for t in range(steps + 1)]
    path = [0.25 * t for t in range(steps + 1)]
    return dist, path


def make_trace(*episodes: tuple[list[float], list[float], bool], geo=None) -> EpisodeTrace:
    return EpisodeTrace.from_sequences(
        distance=[e[0] for e in episodes],
        path_length=[e[1] for e in episodes],
        success=[e[2] for e in episodes],
        geodesic_start=geo,
    )


def valid_kwargs(**overrides) -> dict[str, torch.Tensor]:
    kwargs = {
        "distance": torch.tensor([[2.0, 1.0, 0.0], [1.0, 1.0, 1.0]]),
        "path_length": torch.tensor([[0.0, 1.0, 2.0], [0.0, 0.0, 0.0]]),
        "num_steps": torch.tensor([2, 0]),
        "success": torch.tensor([True, False]),
        "geodesic_start": torch.tensor([2.0, 1.0]),
    }
    kwargs.update(overrides)
    return kwargs


# ----------------------------------------------------------------------------- fixed limit


def test_straight_success_spl_one() -> None:
    m = episode_metrics(make_trace((*straight_success(), True)))
    assert m["success"].tolist() == [True]
    assert m["spl"].item() == pytest.approx(1.0)
    assert m["dts"].item() == pytest.approx(0.0)
    # L = 5 * (2 / 0.25 + 360 / 30) = 100 >= 9: unchanged under the dynamic limit.
    assert m["dynamic_limit"].tolist() == [100]
    assert m["dynamic_limit"].dtype == torch.int64
    assert m["d_success"].tolist() == [True]
    assert m["d_spl"].item() == pytest.approx(1.0)
    assert m["d_dts"].item() == pytest.approx(0.0)


def test_longer_successful_path_spl_two_thirds() -> None:
    m = episode_metrics(make_trace((*long_success(), True)))
    assert m["success"].tolist() == [True]
    assert m["spl"].item() == pytest.approx(2.0 / 3.0)
    assert m["d_spl"].item() == pytest.approx(2.0 / 3.0)


def test_failure_dts() -> None:
    m = episode_metrics(make_trace((*failure_at_1_3(), False)))
    assert m["success"].tolist() == [False]
    assert m["spl"].item() == 0.0
    assert m["dts"].item() == pytest.approx(1.3)
    assert m["d_dts"].item() == pytest.approx(1.3)


def test_spl_uses_geodesic_start_not_first_distance() -> None:
    dist, path = straight_success()  # p = 2.0
    m = episode_metrics(make_trace((dist, path, True), geo=[1.5]))
    assert m["spl"].item() == pytest.approx(1.5 / 2.0)
    # p < l (e.g. a noisy geodesic): SPL is capped at 1.
    m = episode_metrics(make_trace((dist, path, True), geo=[2.5]))
    assert m["spl"].item() == pytest.approx(1.0)


def test_degenerate_zero_reference_and_path_counts_as_spl_one() -> None:
    m = episode_metrics(make_trace(([0.0, 0.0], [0.0, 0.0], True)))
    assert m["spl"].item() == 1.0


def test_fixed_metrics_cut_at_max_steps() -> None:
    dist, path = late_success(120)
    m = episode_metrics(make_trace((dist, path, True)), max_steps=110)
    assert m["success"].tolist() == [False]
    assert m["spl"].item() == 0.0
    assert m["dts"].item() == pytest.approx(2.0 - 2.0 * 110 / 120)
    # The dynamic limit (100) is below max_steps, so it is unaffected.
    assert m["dynamic_limit"].tolist() == [100]


# ----------------------------------------------------------------------------- dynamic limit


def test_late_success_counts_for_sr_not_dsr() -> None:
    dist, path = late_success(120)
    m = episode_metrics(make_trace((dist, path, True)))
    assert m["dynamic_limit"].tolist() == [100]
    assert m["success"].tolist() == [True]
    assert m["spl"].item() == pytest.approx(2.0 / 30.0)  # p = 120 * 0.25 = 30
    assert m["dts"].item() == pytest.approx(0.0)
    assert m["d_success"].tolist() == [False]
    assert m["d_spl"].item() == 0.0
    # distance after step 100 = 2 - 2 * 100 / 120 = 1/3
    assert m["d_dts"].item() == pytest.approx(1.0 / 3.0)
    assert m["d_dts"].item() == pytest.approx(dist[100])


def test_exactly_at_limit_is_success_one_more_is_not() -> None:
    at, at_p = late_success(100)
    over, over_p = late_success(101)
    m = episode_metrics(make_trace((at, at_p, True), (over, over_p, True)))
    assert m["dynamic_limit"].tolist() == [100, 100]
    assert m["d_success"].tolist() == [True, False]
    assert m["d_spl"][0].item() == pytest.approx(2.0 / 25.0)
    assert m["d_spl"][1].item() == 0.0
    assert m["d_dts"][0].item() == pytest.approx(0.0)
    assert m["d_dts"][1].item() == pytest.approx(2.0 - 2.0 * 100 / 101)


def test_failure_longer_than_limit_dts_read_at_limit() -> None:
    # 150-step failure; distance after step t = 3 - t / 100, ends at 1.5.
    dist = [3.0 - t / 100 for t in range(151)]
    path = [0.25 * t for t in range(151)]
    m = episode_metrics(make_trace((dist, path, False), geo=[2.0]))
    assert m["dts"].item() == pytest.approx(1.5)
    assert m["d_dts"].item() == pytest.approx(2.0)  # after step 100


def test_alpha_changes_limit() -> None:
    dist, path = late_success(120)
    trace = make_trace((dist, path, True))
    m = episode_metrics(trace, alpha=10.0)  # L = 200
    assert m["dynamic_limit"].tolist() == [200]
    assert m["d_success"].tolist() == [True]
    assert m["d_spl"].item() == pytest.approx(2.0 / 30.0)
    m = episode_metrics(trace, alpha=2.5)  # L = 50
    assert m["dynamic_limit"].tolist() == [50]
    assert m["d_success"].tolist() == [False]
    assert m["d_dts"].item() == pytest.approx(2.0 - 2.0 * 50 / 120)
    # Fixed-limit metrics do not depend on alpha.
    assert m["success"].tolist() == [True]


def test_dynamic_step_limit_values() -> None:
    geo = torch.tensor([0.0, 2.0, 2.1, 5.0, 100.0])
    # 5 * (0 + 12) = 60; 100; 5 * (8.4 + 12) = 102; 5 * (20 + 12) = 160; 5 * 412 -> 500
    assert dynamic_step_limit(geo).tolist() == [60, 100, 102, 160, 500]
    assert dynamic_step_limit(geo, max_steps=120).tolist() == [60, 100, 102, 120, 120]
    # d = 0.5, theta = 90: 5 * (2 / 0.5 + 4) = 40
    assert dynamic_step_limit(
        torch.tensor([2.0]), forward_step=0.5, turn_angle_deg=90
    ).tolist() == [40]
    # floor: 5 * (0.1 / 0.25 + 12) = 62
    assert dynamic_step_limit(torch.tensor([0.1])).tolist() == [62]
    assert dynamic_step_limit(2.0).item() == 100


def test_dynamic_step_limit_survives_float_round_off() -> None:
    # 0.3 / 0.1 == 2.9999999999999996 in floats; the exact bound is 1 * (3 + 1) = 4.
    limit = dynamic_step_limit(torch.tensor([0.3], dtype=torch.float64), 1.0, 0.1, 360.0)
    assert limit.tolist() == [4]
    assert dynamic_step_limit(0.3, 1.0, 0.1, 360.0).item() == 4
    # float32(2.1) = 2.0999999; naive floor(5 * (8.4 + 12)) would give 101, not 102.
    assert dynamic_step_limit(torch.tensor([2.1], dtype=torch.float32)).tolist() == [102]
    # ... but a bound genuinely below an integer is still floored: 5 * (8.36 + 12) = 101.8.
    assert dynamic_step_limit(torch.tensor([2.09], dtype=torch.float32)).tolist() == [101]


def test_dynamic_step_limit_rejects_bad_geodesic() -> None:
    with pytest.raises(ValueError, match="geodesic_start: must be >= 0"):
        dynamic_step_limit(torch.tensor([2.0, -0.5]))
    with pytest.raises(ValueError, match="geodesic_start: must be >= 0"):
        dynamic_step_limit(torch.tensor([float("nan")]))


# ----------------------------------------------------------------------------- summary


def test_summarize_mixed_batch() -> None:
    dist, path = late_success(120)
    trace = make_trace(
        (*straight_success(), True),
        (*long_success(), True),
        (*failure_at_1_3(), False),
        (dist, path, True),
    )
    s = summarize(episode_metrics(trace))
    assert s["episodes"] == 4
    assert s["SR"] == pytest.approx(0.75)
    assert s["SPL"] == pytest.approx((1.0 + 2.0 / 3.0 + 0.0 + 2.0 / 30.0) / 4)
    assert s["DTS"] == pytest.approx(1.3 / 4)
    assert s["D-SR"] == pytest.approx(0.5)
    assert s["D-SPL"] == pytest.approx((1.0 + 2.0 / 3.0) / 4)
    assert s["D-DTS"] == pytest.approx((1.3 + 1.0 / 3.0) / 4)
    expected_keys = {"episodes"} | {
        f"{name}{suffix}"
        for name in ("SR", "SPL", "DTS", "D-SR", "D-SPL", "D-DTS")
        for suffix in ("", "_ci")
    }
    assert set(s) == expected_keys
    assert all(isinstance(v, float) for k, v in s.items() if k != "episodes")


def test_summarize_ci_half_width_by_hand() -> None:
    success = torch.tensor([True, False, False, True, True])
    zeros = torch.zeros(5)
    per_ep = {
        "success": success,
        "spl": zeros,
        "dts": torch.tensor([1.0, 2.0, 3.0, 4.0, 5.0]),
        "d_success": success,
        "d_spl": zeros,
        "d_dts": zeros,
    }
    s = summarize(per_ep)
    # mean 0.6; sample variance = (3 * 0.4**2 + 2 * 0.6**2) / 4 = 0.3
    assert s["SR"] == pytest.approx(0.6)
    assert s["SR_ci"] == pytest.approx(1.96 * math.sqrt(0.3) / math.sqrt(5))
    assert s["SR_ci"] == pytest.approx(0.480100, abs=1e-6)
    # dts: mean 3, sample variance 10 / 4 = 2.5
    assert s["DTS"] == pytest.approx(3.0)
    assert s["DTS_ci"] == pytest.approx(1.96 * math.sqrt(2.5 / 5))
    assert s["SPL_ci"] == 0.0


def test_summarize_single_episode_ci_zero() -> None:
    s = summarize(episode_metrics(make_trace((*failure_at_1_3(), False))))
    assert s["episodes"] == 1
    assert s["DTS"] == pytest.approx(1.3)
    assert all(s[f"{n}_ci"] == 0.0 for n in ("SR", "SPL", "DTS", "D-SR", "D-SPL", "D-DTS"))


def test_summarize_rejects_bad_input() -> None:
    per_ep = episode_metrics(make_trace((*failure_at_1_3(), False)))
    with pytest.raises(ValueError, match="missing keys.*d_dts"):
        summarize({k: v for k, v in per_ep.items() if k != "d_dts"})
    with pytest.raises(ValueError, match="no episodes"):
        summarize({k: torch.zeros(0) for k in per_ep})
    bad = dict(per_ep, spl=torch.zeros(3))
    with pytest.raises(ValueError, match="spl: expected shape"):
        summarize(bad)


# ----------------------------------------------------------------------------- trace


def test_from_sequences_pads_ragged_by_repeating_last() -> None:
    trace = EpisodeTrace.from_sequences(
        distance=[[2.0, 1.5], [3.0, 2.5, 2.0, 1.5], [1.0]],
        path_length=[[0.0, 0.5], [0.0, 0.5, 1.0, 1.5], [0.0]],
        success=[False, False, False],
    )
    assert trace.distance.tolist() == [
        [2.0, 1.5, 1.5, 1.5],
        [3.0, 2.5, 2.0, 1.5],
        [1.0, 1.0, 1.0, 1.0],
    ]
    assert trace.path_length.tolist() == [
        [0.0, 0.5, 0.5, 0.5],
        [0.0, 0.5, 1.0, 1.5],
        [0.0, 0.0, 0.0, 0.0],
    ]
    assert trace.num_steps.tolist() == [1, 3, 0]
    assert trace.num_steps.dtype == torch.int64
    assert trace.success.dtype == torch.bool
    assert trace.geodesic_start.tolist() == [2.0, 3.0, 1.0]  # defaults to distance[:, 0]
    assert trace.num_episodes == 3
    assert trace.padded_steps == 3


def test_from_sequences_accepts_tensors_and_dtype() -> None:
    trace = EpisodeTrace.from_sequences(
        distance=[torch.tensor([2.0, 1.0]), torch.tensor([1.0, 0.5, 0.0])],
        path_length=[torch.tensor([0.0, 1.0]), torch.tensor([0.0, 0.5, 1.0])],
        success=torch.tensor([False, True]),
        geodesic_start=[2.0, 1.0],
        dtype=torch.float64,
    )
    assert trace.distance.dtype == torch.float64
    assert trace.distance[0].tolist() == [2.0, 1.0, 1.0]
    m = episode_metrics(trace)
    assert m["spl"].tolist() == [0.0, 1.0]


def test_padding_does_not_change_metrics() -> None:
    dist, path = failure_at_1_3()
    alone = episode_metrics(make_trace((dist, path, False)))
    padded = episode_metrics(make_trace((dist, path, False), (*late_success(120), True)))
    for key, value in alone.items():
        assert torch.equal(padded[key][:1], value), key


def test_trace_is_frozen() -> None:
    trace = EpisodeTrace(**valid_kwargs())
    with pytest.raises(AttributeError):
        trace.success = torch.tensor([False, False])  # type: ignore[misc]


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"distance": torch.zeros(2)}, r"distance: expected shape \(E, T\+1\)"),
        ({"distance": torch.zeros(2, 0)}, r"distance: expected shape \(E, T\+1\)"),
        ({"distance": [[0.0]]}, "distance: expected a torch.Tensor"),
        ({"distance": torch.zeros(2, 3, dtype=torch.int64)}, "distance: expected a floating"),
        ({"path_length": torch.zeros(2, 4)}, r"path_length: expected shape \(E, T\+1\)"),
        ({"num_steps": torch.tensor([2, 0, 1])}, r"num_steps: expected shape \(E,\)"),
        ({"num_steps": torch.tensor([2, 0], dtype=torch.int32)}, "num_steps: expected dtype"),
        ({"success": torch.tensor([1, 0])}, "success: expected dtype torch.bool"),
        ({"geodesic_start": torch.tensor([2, 1])}, "geodesic_start: expected a floating"),
        ({"geodesic_start": torch.tensor([2.0])}, r"geodesic_start: expected shape \(E,\)"),
        (
            {"distance": torch.tensor([[2.0, float("nan"), 0.0], [1.0, 1.0, 1.0]])},
            "distance: contains NaN .*episode 0, step 1",
        ),
        (
            {"path_length": torch.tensor([[0.0, 1.0, float("inf")], [0.0, 0.0, 0.0]])},
            "path_length: contains inf",
        ),
        (
            {"distance": torch.tensor([[2.0, 1.0, 0.0], [1.0, -0.5, 1.0]])},
            "distance: must be >= 0 .*episode 1, step 1",
        ),
        ({"geodesic_start": torch.tensor([2.0, -1.0])}, "geodesic_start: must be >= 0"),
        ({"num_steps": torch.tensor([3, 0])}, "num_steps: episode 0 has num_steps=3, beyond"),
        ({"num_steps": torch.tensor([2, -1])}, "num_steps: must be >= 0"),
        ({"success": torch.tensor([True, True])}, "success: episode 1 .*num_steps=0"),
    ],
)
def test_trace_validation(overrides: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        EpisodeTrace(**valid_kwargs(**overrides))


def test_from_sequences_validation() -> None:
    with pytest.raises(ValueError, match="path_length: episode 1 has 2 entries"):
        EpisodeTrace.from_sequences([[1.0], [1.0, 0.5, 0.0]], [[0.0], [0.0, 0.5]], [False, True])
    with pytest.raises(ValueError, match="path_length: expected 2 episodes"):
        EpisodeTrace.from_sequences([[1.0], [1.0]], [[0.0]], [False, False])
    with pytest.raises(ValueError, match="distance: episode 0 must be a non-empty 1-D"):
        EpisodeTrace.from_sequences([[]], [[]], [False])
    with pytest.raises(ValueError, match="distance: expected at least one episode"):
        EpisodeTrace.from_sequences([], [], [])


# ----------------------------------------------------------------------------- arguments


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"alpha": 0.0}, r"alpha: must be a finite number > 0"),
        ({"alpha": -1.0}, r"alpha: must be a finite number > 0"),
        ({"alpha": float("nan")}, r"alpha: must be a finite number > 0"),
        ({"forward_step": 0.0}, r"forward_step: must be a finite number > 0"),
        ({"turn_angle_deg": 0.0}, r"turn_angle_deg: must be in \(0, 360\]"),
        ({"turn_angle_deg": 361.0}, r"turn_angle_deg: must be in \(0, 360\]"),
        ({"max_steps": 0}, r"max_steps: must be an int >= 1"),
        ({"max_steps": 2.5}, r"max_steps: must be an int >= 1"),
    ],
)
def test_bad_arguments(kwargs: dict, match: str) -> None:
    trace = make_trace((*straight_success(), True))
    with pytest.raises(ValueError, match=match):
        episode_metrics(trace, **kwargs)
    with pytest.raises(ValueError, match=match):
        dynamic_step_limit(torch.tensor([2.0]), **kwargs)


def test_turn_angle_360_allowed() -> None:
    assert dynamic_step_limit(torch.tensor([2.0]), turn_angle_deg=360.0).tolist() == [45]


def test_episode_metrics_rejects_non_trace() -> None:
    with pytest.raises(ValueError, match="trace: expected an EpisodeTrace"):
        episode_metrics({"distance": torch.zeros(1, 1)})  # type: ignore[arg-type]


def test_docstring_examples() -> None:
    result = doctest.testmod(metrics, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0


def test_spl_distance_object_adds_the_success_distance_to_the_reference():
    """D = 2 m to the region, a 3 m path, success: SPL 2/3 with the region distance;
    SemExp's start-to-object distance (2 + 1 m) gives min(1, 3/3) = 1. The dynamic limit
    stays at floor(5 * (2 / 0.25 + 12)) = 100 either way."""
    trace = EpisodeTrace.from_sequences([[2.0, 1.0, 0.0, 0.0]], [[0.0, 1.5, 3.0, 3.0]],
                                        success=[True])
    region = episode_metrics(trace)
    obj = episode_metrics(trace, spl_extra=metrics.spl_extra("object"))
    assert region["spl"].item() == pytest.approx(2 / 3)
    assert obj["spl"].item() == pytest.approx(1.0)
    assert region["dynamic_limit"].item() == obj["dynamic_limit"].item() == 100
    long = EpisodeTrace.from_sequences([[2.0, 0.0, 0.0]], [[0.0, 6.0, 6.0]], success=[True])
    assert episode_metrics(long, spl_extra=1.0)["spl"].item() == pytest.approx(3 / 6)
    with pytest.raises(ValueError, match="spl_distance='crow'.*allowed"):
        metrics.spl_extra("crow")
    with pytest.raises(ValueError, match="spl_extra"):
        episode_metrics(trace, spl_extra=float("nan"))
