"""The house-resampling interval: wide where houses disagree, the per-episode one where
every episode is its own house, the cluster-robust one for equal houses, zero where
nothing varies."""

import math

import pytest
import torch

from torchnav.eval.house_bootstrap import bootstrap_half_width, house_half_widths
from torchnav.eval.metrics import summarize


def test_two_houses_that_disagree_give_the_wide_interval():
    values = torch.tensor([1.0] * 30 + [0.0] * 30)
    by_house = bootstrap_half_width(values, ["a"] * 30 + ["b"] * 30)
    by_episode = summarize({k: values for k in ("success", "spl", "dts", "d_success",
                                                "d_spl", "d_dts")})["SR_ci"]
    assert by_house == pytest.approx(0.5)  # the mean is 0, 0.5 or 1 with chance 1/4, 1/2, 1/4
    assert by_episode < 0.15


def test_one_episode_per_house_matches_the_normal_interval():
    gen = torch.Generator().manual_seed(1)
    values = (torch.rand(400, generator=gen) < 0.7).double()
    normal = 1.96 * float(values.std()) / math.sqrt(400)
    got = bootstrap_half_width(values, [str(i) for i in range(400)], seed=3)
    assert got == pytest.approx(normal, rel=0.1)


def test_equal_houses_match_the_cluster_robust_interval():
    # 40 houses of 5 episodes, success rates spread by house: the interval of the mean of
    # clusters is 1.96 sd(house means) / sqrt(houses) (the episodes' within-house noise is
    # in the house means already; resampling episodes too would count it twice)
    gen = torch.Generator().manual_seed(2)
    rate = 0.3 + 0.5 * torch.rand(40, 1, generator=gen)
    values = (torch.rand(40, 5, generator=gen) < rate).double()
    robust = 1.96 * float(values.mean(1).std()) / math.sqrt(40)
    got = bootstrap_half_width(values.reshape(-1), [str(i // 5) for i in range(200)], seed=3)
    assert got == pytest.approx(robust, rel=0.1)
    assert bootstrap_half_width(torch.ones(20), ["a"] * 10 + ["b"] * 10) == 0.0


def test_every_metric_gets_a_house_interval_and_bad_input_is_named():
    per = {k: torch.tensor([1.0, 0.0, 1.0, 1.0]) for k in ("success", "spl", "dts",
                                                            "d_success", "d_spl", "d_dts")}
    out = house_half_widths(per, ["a", "a", "b", "b"])
    assert set(out) == {f"{m}_ci_house" for m in ("SR", "SPL", "DTS", "D-SR", "D-SPL", "D-DTS")}
    with pytest.raises(ValueError, match="houses"):
        bootstrap_half_width(torch.ones(3), ["a"])
