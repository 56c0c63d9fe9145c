"""Hand-computed checks for torchnav.eval.paired (the sign test of two policies' runs)."""

from __future__ import annotations

import json

import pytest

from torchnav.eval.paired import (
    compare,
    difference,
    episode_houses,
    episode_means,
    main,
    pooled_summary,
    sign_test_p,
)


def test_sign_test_matches_the_binomial_tail():
    assert sign_test_p(5, 0) == 0.062  # 2 * 0.5^5
    assert sign_test_p(1, 1) == 1.0
    assert sign_test_p(8, 2) == sign_test_p(2, 8) == round(2 * (1 + 10 + 45) / 1024, 3)


def test_compare_counts_discordant_episodes_of_two_runs(tmp_path):
    for name, succ in (("a", [1, 1, 0, 1, 0]), ("b", [0, 1, 1, 0, 0])):
        d = tmp_path / name
        d.mkdir()
        (d / "episodes.jsonl").write_text("".join(
            json.dumps({"episode_index": i, "success": s}) + "\n" for i, s in enumerate(succ)))
    a, b = episode_means(tmp_path / "a"), episode_means(tmp_path / "b")
    assert compare(a, b) == (2, 1, 1.0)  # A wins episodes 0 and 3, loses 2
    assert compare({9: 1.0, **a}, b)[:2] == (2, 1)  # an episode only A holds is left out
    with pytest.raises(ValueError, match="share no episode_index"):
        compare({7: 1.0}, b)
    with pytest.raises(FileNotFoundError, match="run_dir="):
        episode_means(tmp_path)


def _run(path, rows):
    path.mkdir()
    path.joinpath("episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return path


def _row(i, success, spl):
    return {"episode_index": i, "success": success, "spl": spl, "dts": 1.0 - success,
            "d_success": success, "d_spl": spl, "d_dts": 2.0 * (1.0 - success)}


def test_seeds_of_one_policy_pool_per_episode_over_the_shared_episodes(tmp_path, capsys,
                                                                      monkeypatch):
    a0 = _run(tmp_path / "a0", [_row(0, 1, 0.5), _row(1, 0, 0.0), _row(2, 0, 0.0),
                                _row(3, 1, 1.0)])  # episode 3: not in a1, so left out
    a1 = _run(tmp_path / "a1", [_row(0, 1, 0.3), _row(1, 1, 0.6), _row(2, 0, 0.0)])
    b0 = _run(tmp_path / "b0", [_row(0, 0, 0.0), _row(1, 1, 0.2), _row(2, 1, 0.4)])
    b1 = _run(tmp_path / "b1", [_row(0, 1, 0.1), _row(1, 0, 0.0), _row(2, 0, 0.0)])
    with open(b1 / "episodes.jsonl", "a") as f:
        f.write('{"episode_index": 7, "succ')  # a torn last line, as a killed run leaves
    a, b = episode_means([a0, a1]), episode_means([b0, b1])
    assert a == {0: 1.0, 1: 0.5, 2: 0.0} and b == {0: 0.5, 1: 0.5, 2: 0.5}
    assert episode_means([a0, a1], "spl") == pytest.approx({0: 0.4, 1: 0.3, 2: 0.0})
    assert compare(a, b) == (1, 1, 1.0)  # 1 > 0.5 won, 0.5 = 0.5 tied, 0 < 0.5 lost
    pooled = pooled_summary([a0, a1], [0, 1, 2])
    assert pooled["SR"] == 0.5 and pooled["SPL"] == pytest.approx(0.7 / 3)
    assert pooled["D-DTS"] == 1.0  # per-episode means 0, 1, 2
    # the CI is over the 3 episodes' means (1, 0.5, 0): 1.96 * 0.5 / sqrt(3) = 0.566; over
    # the 6 runs' outcomes (1, 0, 0, 1, 1, 0) it would be 1.96 * 0.548 / sqrt(6) = 0.438
    assert pooled["SR_ci"] == pytest.approx(0.5658, abs=1e-4)
    monkeypatch.setattr("sys.argv", ["paired", f"{a0},{a1}", f"{b0},{b1}"])
    main()
    out = capsys.readouterr().out
    assert "| A (2 runs) | 3 | 0.500 ± 0.566" in out and "| B (2 runs) | 3 | 0.500 ± 0.000" in out
    assert "3 shared episodes: A won 1, lost 1, two-sided sign test p = 1.0" in out
    monkeypatch.setattr("sys.argv", ["paired", f"{a0},{a1}", str(b0)])
    with pytest.raises(SystemExit):
        main()
    assert "run_a has 2 runs and run_b 1" in capsys.readouterr().err
    with pytest.raises(KeyError, match="key=reward: episode 0"):
        episode_means(b0, "reward")
    gap = _run(tmp_path / "gap", [_row(0, 1, 0.5), {"episode_index": 1, "success": 1.0}])
    with pytest.raises(KeyError, match="key=spl: episode 1 of"):
        episode_means(gap, "spl")
    with pytest.raises(ValueError, match="run_dirs"):
        episode_means([])


def test_the_difference_has_an_interval_that_resamples_houses(tmp_path, capsys, monkeypatch):
    """A beats B in every episode of house h1 and ties in h2: over episodes the gain looks
    firm, resampling the two houses it does not."""
    def rows(success_h1):
        return [dict(_row(i, success_h1 if i < 10 else 1, 0.5), scene_id="h1" if i < 10
                     else "h2") for i in range(20)]
    a, b = _run(tmp_path / "a", rows(1)), _run(tmp_path / "b", rows(0))
    d = difference(episode_means(a), episode_means(b), episode_houses(a))
    assert d["mean"] == 0.5 and d["ci"] < 0.25 and d["ci_house"] == pytest.approx(0.5)
    assert pooled_summary([a], list(range(20)))["SR_ci_house"] == 0.0  # A: SR 1 everywhere
    monkeypatch.setattr("sys.argv", ["paired", str(a), str(b)])
    main()
    out = capsys.readouterr().out
    assert "SR difference A - B: +0.500 (95 % over episodes ± 0.225" in out  # 1.96 sd / 4.47
    assert "resampling houses ± 0.500" in out
