"""A tiny study runs end to end through hydra's joblib launcher, and resumes after a kill.

Two rows on val_mini: the Frontier heuristic (4 short episodes) and an RL row (one PPO
iteration of a tiny SemExp-CNN policy, evaluated with its untrained start). The first
run is killed (its whole process group) once the heuristic row has recorded an episode;
the second run reuses the finished training, resumes the heuristic row, runs the RL
evaluations and writes the table.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from torchnav.study.plan import StudySettings, run_dirs
from torchnav.study.status import study_status
from torchnav.study.tables import load_table

ROOT = Path(__file__).resolve().parents[1]
TINY_TABLE = """\
title: tiny
reference: frontier
train_frames: 4
rows:
  frontier:
    eval: [policy=frontier]
  rl:
    train: [network=semexp, train.compile=false, train.num_envs=2, train.horizon=2,
            train.macro_steps=2, train.max_steps=8, train.num_scenes=1]
    eval: []
"""

EVAL_OVERRIDES = ("eval.num_envs=1", "eval.max_steps=40", "eval.macro_steps=5")


def study(tmp_path: Path, *extra: str) -> list[str]:
    (tmp_path / "tables").mkdir(exist_ok=True)
    (tmp_path / "tables" / "tiny.yaml").write_text(TINY_TABLE)
    return [sys.executable, str(ROOT / "recipes" / "study.py"), "table=tiny",
            f"table_dir={tmp_path / 'tables'}", "split=val_mini", "episodes=4",
            f"out_root={tmp_path / 'study'}", "rl_seeds=[0]", "jobs=1",
            "eval_overrides=[" + ",".join(f'"{o}"' for o in EVAL_OVERRIDES) + "]",
            *extra]


def env() -> dict:
    return {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}


def test_tiny_study_resumes_after_a_kill_and_writes_its_table(tmp_path):
    root = tmp_path / "study_val_mini" / "tiny"
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "tiny.yaml").write_text(TINY_TABLE)
    settings = StudySettings(split="val_mini", episodes=4, rl_seeds=(0,),
                             out_root=str(tmp_path / "study"), eval_overrides=EVAL_OVERRIDES)
    tiny = load_table("tiny", tmp_path / "tables")
    episodes = run_dirs(settings, tiny, tiny.rows["frontier"])[0] / "episodes.jsonl"
    assert episodes.parent.parent.parent == tmp_path / "study_val_mini" / "evals"
    first = subprocess.Popen(study(tmp_path), cwd=ROOT, env=env(), start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while not (episodes.exists() and episodes.read_text().count("\n") >= 1):
        assert first.poll() is None, "the study ended before it could be killed"
        assert time.monotonic() < deadline, "no episode recorded in time"
        time.sleep(0.1)
    os.killpg(first.pid, signal.SIGKILL)
    first.wait()
    kept = episodes.read_text().splitlines()
    assert 1 <= len(kept) < 4  # killed in the middle of the heuristic row

    second = subprocess.run(study(tmp_path), cwd=ROOT, env=env(), capture_output=True,
                            text=True, timeout=400)
    assert second.returncode == 0, second.stdout[-3000:] + second.stderr[-3000:]
    out = second.stdout + second.stderr
    assert "finished checkpoint reused" in out  # trained before the kill: not retrained
    assert f"{len(kept)} of 4 episodes already done" in out
    assert episodes.read_text().splitlines()[:len(kept)] == kept  # nothing computed lost

    table = json.loads((root / "table.json").read_text())
    rows = {r["row"]: r for r in table["rows"]}
    assert rows["frontier"]["episodes"] == rows["rl"]["episodes"] == 4
    assert rows["rl"]["vs_ref_SR"]["episodes"] == 4
    assert rows["rl"]["learning_SR"]["episodes"] == 4  # trained vs its untrained start
    assert "eval.success_rule=geodesic" in table["rule"]
    assert "](results_forest.png)" in (root.parent / "results.md").read_text()
    assert (root.parent / "results_forest.png").exists()  # the picture beside its page
    for name in ("table.md", "table.csv", "failures.md", "failures.json", "sankey_rl.html",
                 "sankey_rl.png", "funnel_frontier.html", "funnel_frontier.png",
                 "funnel_rl.html", "funnel_rl.png", "forest.png"):
        assert (root / name).exists(), name
    failures = json.loads((root / "failures.json").read_text())["rows"]
    for row in ("frontier", "rl"):  # fresh records: a funnel over every episode
        assert sum(p["episodes"] for p in failures[row]["funnel"]) == 4, row

    status = [s.line() for s in study_status(settings, [tiny])]
    assert all(" done " in x for x in status), status
    assert status[1].endswith("episodes 4 (untrained start 4) of 4, training 1/1 iterations")
