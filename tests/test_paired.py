"""Hand-computed checks for torchnav.eval.paired (the sign test of two policies' runs)."""

from __future__ import annotations

import json

import pytest

from torchnav.eval.paired import compare, episode_means, main, pooled_summary, sign_test_p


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
    s0 = _run(tmp_path / "a0", [_row(0, 1, 0.5), _row(1, 0, 0.0), _row(2, 1, 1.0)])
    s1 = _run(tmp_path / "a1", [_row(0, 1, 0.3), _row(1, 0, 0.0)])  # episode 2 not run
    b = _run(tmp_path / "b", [_row(0, 0, 0.0), _row(1, 1, 0.2), _row(2, 1, 0.4)])
    assert episode_means([s0, s1]) == {0: 1.0, 1: 0.0}
    assert episode_means([s0, s1], "spl") == pytest.approx({0: 0.4, 1: 0.0})
    assert compare(episode_means([s0, s1]), episode_means(b)) == (1, 1, 1.0)
    pooled = pooled_summary([s0, s1], [0, 1])
    assert pooled["SR"] == 0.5 and pooled["SPL"] == pytest.approx(0.2) and pooled["D-DTS"] == 1.0
    # the CI is over the 2 episodes' means (1, 0): 1.96 * 0.707 / sqrt(2); over the 4 runs'
    # outcomes (1, 1, 0, 0) it would be 1.96 * 0.577 / 2 = 0.566
    assert pooled["SR_ci"] == pytest.approx(0.98)
    monkeypatch.setattr("sys.argv", ["paired", f"{s0},{s1}", str(b)])
    main()
    out = capsys.readouterr().out
    assert "| A (2 runs) | 2 | 0.500 ± 0.980" in out and "| B (1 run) | 2 | 0.500 ±" in out
    assert "A won 1, lost 1, two-sided sign test p = 1.0" in out
    with pytest.raises(KeyError, match="key='reward'"):
        episode_means(b, "reward")
    with pytest.raises(ValueError, match="run_dirs"):
        episode_means([])
