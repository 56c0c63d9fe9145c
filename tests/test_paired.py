"""Hand-computed checks for torchnav.eval.paired (the sign test of two evaluation runs)."""

from __future__ import annotations

import json

import pytest

from torchnav.eval.paired import compare, sign_test_p, successes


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
    a, b = successes(tmp_path / "a"), successes(tmp_path / "b")
    assert compare(a, b) == (2, 1, 1.0)  # A wins episodes 0 and 3, loses 2
    assert compare({9: 1.0, **a}, b)[:2] == (2, 1)  # an episode only A holds is left out
    with pytest.raises(ValueError, match="share no episode_index"):
        compare({7: 1.0}, b)
    with pytest.raises(FileNotFoundError, match="run_dir="):
        successes(tmp_path)
