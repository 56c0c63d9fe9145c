"""Nothing is lost under SIGKILL: an evaluation or a training killed at a named point
(``tests/_kill_driver.py``) and started again ends as the uninterrupted run does."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from torchnav.evaluation import evaluate
from torchnav.policy.learning_curve import read_scalars
from torchnav.recipe_config import compose_config

ROOT = Path(__file__).resolve().parents[1]
EVAL = ["eval.num_episodes=3", "eval.num_envs=2", "eval.max_steps=20", "eval.macro_steps=5",
        "progress=false", "threads=1"]
TRAIN = ["network=semexp", "progress=false", "threads=1", "train.num_envs=2",
         "train.horizon=2", "train.macro_steps=2", "train.max_steps=8", "train.num_scenes=1",
         "train.eval_episodes=1", "train.eval_num_envs=1", "train.eval_every=100",
         "train.ppo.minibatch=2", "train.ppo.lr=1e-3", "train.compile=false",
         "train.total_frames=12", "train.checkpoint_every=1"]  # 3 iterations of 4 frames
SUMMARIES = ("summary.md", "summary.json", "summary.csv", "failures.json")


def _killed(recipe: str, point: str, n: int, *overrides: str) -> int:
    """Run ``recipe`` in a subprocess that SIGKILLs itself at ``point``; its status."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, str(ROOT / "tests" / "_kill_driver.py"), recipe,
                           point, str(n), *overrides], env=env, capture_output=True,
                          timeout=600).returncode


def _lines(path: Path) -> list[str]:
    text = path.read_text()
    assert not text or text.endswith("\n"), "a torn last line"
    return text.splitlines()


def test_evaluation_killed_mid_episode_and_in_its_summaries_ends_as_uninterrupted(
        tmp_path, store):
    fresh = evaluate(compose_config("evaluate", [*EVAL, f"out_dir={tmp_path / 'fresh'}"]),
                     store)
    out = tmp_path / "killed"
    args = [*EVAL, f"out_dir={out}"]
    assert _killed("evaluate", "step", 22, *args) == -9  # inside the third episode
    assert 1 <= len(_lines(out / "episodes.jsonl")) < 3 and not (out / "summary.md").exists()
    assert _killed("evaluate", "summary", 2, *args) == -9  # summary.json half written
    assert len(_lines(out / "episodes.jsonl")) == 3
    assert _killed("evaluate", "none", 0, *args) == 0
    rows = [json.loads(x) for x in _lines(out / "episodes.jsonl")]
    assert sorted(r["episode_index"] for r in rows) == [0, 10, 20]  # no duplicate: 3 houses
    assert sorted(rows, key=lambda r: r["episode_index"]) == fresh.records
    for name in SUMMARIES:
        assert (out / name).read_text() == (fresh.out_dir / name).read_text(), name


def _weights(out: Path) -> dict[str, torch.Tensor]:
    return torch.load(out / "policy.pt", weights_only=True)["model"]


@pytest.mark.parametrize("workers, kills", [
    (1, [("update", 2), ("save", 1), ("iteration", 1)]),  # in, in checkpointing, between
    (2, [("update", 2)]),
])
def test_training_killed_inside_and_between_iterations_resumes_exactly(tmp_path, workers,
                                                                       kills):
    run = [*TRAIN, f"train.workers={workers}"]
    fresh = tmp_path / "fresh"  # run as the killed ones are (one torch thread)
    assert _killed("train_ppo", "none", 0, *run, f"out_dir={fresh}") == 0
    out = tmp_path / "killed"
    args = [*run, "resume=true", f"out_dir={out}"]
    for point, n in kills:
        assert _killed("train_ppo", point, n, *args) == -9, point
    assert _killed("train_ppo", "none", 0, *args) == 0
    a, b = _weights(fresh), _weights(out)
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    la, lb = read_scalars(fresh / "logs"), read_scalars(out / "logs")
    timing = {"env_steps_per_s", "collect_s", "update_s"}  # wall clock: not repeatable
    assert la.keys() == lb.keys() and "eval_SPL" in la
    for name in la.keys() - timing:
        assert la[name] == lb[name], name
    assert [s for s, _ in lb["reward"]] == [4, 8, 12]  # each iteration logged once
    assert not list(out.glob("*.tmp")) or (out / "checkpoint.pt").exists()
