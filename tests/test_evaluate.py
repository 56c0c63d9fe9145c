"""recipes/evaluate.py: records, summary files, resume without double counting."""

import importlib.util
import json
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("evaluate", ROOT / "recipes" / "evaluate.py")
evaluate = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(evaluate)


def _cfg(out, *overrides):
    with initialize_config_dir(str(ROOT / "conf"), version_base=None):
        return compose("evaluate", overrides=[
            f"out_dir={out}", "progress=false", "threads=2", "eval.num_envs=2",
            "eval.max_steps=20", "eval.macro_steps=5", *overrides])


def test_evaluate_resumes_to_the_same_table(tmp_path, store):
    fresh = evaluate.evaluate(_cfg(tmp_path / "fresh", "eval.num_episodes=2"), store)
    part = tmp_path / "resumed"
    evaluate.evaluate(_cfg(part, "eval.num_episodes=1"), store)  # a run cut short ...
    lines = (part / "episodes.jsonl").read_text().splitlines()
    (part / "episodes.jsonl").write_text(lines[0] + "\n" + lines[0][:20])  # ... mid-write
    resumed = evaluate.evaluate(_cfg(part, "eval.num_episodes=2"), store)
    assert fresh.splitlines()[2].split("|")[2:] == resumed.splitlines()[2].split("|")[2:]
    rows = [json.loads(x) for x in (part / "episodes.jsonl").read_text().splitlines()]
    assert sorted(r["episode_index"] for r in rows) == [0, 1]
    assert {"failure", "spl", "d_spl", "steps", "path_length", "category"} <= set(rows[0])
    for name in ("summary.md", "summary.csv", "summary.json", "failures.json"):
        assert (part / name).exists()


def test_evaluate_refuses_to_resume_another_config(tmp_path, store):
    evaluate.evaluate(_cfg(tmp_path, "eval.num_episodes=1"), store)
    with pytest.raises(ValueError, match="policy.name"):
        evaluate.evaluate(_cfg(tmp_path, "eval.num_episodes=1", "policy=corner"), store)
