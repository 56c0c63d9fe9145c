"""torchnav.evaluation.evaluate: records, summary files, resume without double counting."""

import json

import pytest

from torchnav.eval.summary import results_table
from torchnav.evaluation import evaluate
from torchnav.recipe_config import compose_config


def _cfg(out, *overrides):
    return compose_config("evaluate", [
        f"out_dir={out}", "progress=false", "threads=2", "eval.num_envs=2",
        "eval.max_steps=20", "eval.macro_steps=5", *overrides])


def test_evaluate_resumes_to_the_same_table(tmp_path, store):
    fresh = evaluate(_cfg(tmp_path / "fresh", "eval.num_episodes=2"), store)
    part = tmp_path / "resumed"
    evaluate(_cfg(part, "eval.num_episodes=1"), store)  # a run cut short ...
    lines = (part / "episodes.jsonl").read_text().splitlines()
    (part / "episodes.jsonl").write_text(lines[0] + "\n" + lines[0][:20])  # ... mid-write
    resumed = evaluate(_cfg(part, "eval.num_episodes=2"), store)
    assert fresh.summary == resumed.summary and fresh.records == resumed.records
    assert fresh.report.splitlines()[2] == resumed.report.splitlines()[2]  # the table row
    rows = [json.loads(x) for x in (part / "episodes.jsonl").read_text().splitlines()]
    assert sorted(r["episode_index"] for r in rows) == [0, 1]
    assert {"failure", "spl", "d_spl", "steps", "path_length", "category"} <= set(rows[0])
    for name in ("summary.md", "summary.csv", "summary.json", "failures.json"):
        assert (part / name).exists()
    table = results_table([tmp_path / "fresh", part]).splitlines()
    assert len(table) == 4 and table[2] == table[3] == fresh.report.splitlines()[2]
    with pytest.raises(FileNotFoundError, match="nowhere"):
        results_table([tmp_path / "nowhere"])


def test_evaluate_refuses_to_resume_another_config(tmp_path, store):
    evaluate(_cfg(tmp_path, "eval.num_episodes=1"), store)
    with pytest.raises(ValueError, match="policy.name"):
        evaluate(_cfg(tmp_path, "eval.num_episodes=1", "policy=corner"), store)
