"""A user's mistake in a recipe reads as one line with exit status 2; debug=true or
HYDRA_FULL_ERROR=1 shows the trace."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _recipe(name: str, *args: str, cwd: Path, **env: str) -> subprocess.CompletedProcess:
    environ = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    environ.update(PYTHONPATH=str(ROOT), **env)
    return subprocess.run([sys.executable, str(ROOT / "recipes" / f"{name}.py"), *args,
                           "threads=1"],
                          capture_output=True, text=True, cwd=cwd, env=environ, timeout=300)


@pytest.mark.parametrize("recipe, args, message", [
    ("evaluate", ["eval.num_envs=-1"], "eval.num_envs=-1 must be an int >= 1"),
    ("train_ppo", ["train.num_envs=0"], "train.num_envs=0 must be an int >= 1"),
])
def test_a_bad_field_is_one_line_with_status_2(tmp_path, recipe, args, message):
    run = _recipe(recipe, *args, f"out_dir={tmp_path / 'out'}", cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [f"error: {message}"]
    assert not (tmp_path / "out").exists()


def test_a_bad_checkpoint_is_one_line_and_debug_shows_the_trace(tmp_path):
    noise = tmp_path / "noise.pt"
    noise.write_bytes(os.urandom(64))
    args = ["policy=rl", f"policy.checkpoint={noise}", f"out_dir={tmp_path / 'out'}"]
    run = _recipe("evaluate", *args, cwd=tmp_path)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip() == f"error: not a torchnav policy checkpoint: {noise} " \
                                 "(not a torch file)"
    assert not (tmp_path / "out").exists()  # nothing written: a fixed rerun is not blocked
    for traced in (_recipe("evaluate", *args, "debug=true", cwd=tmp_path),
                   _recipe("evaluate", *args, cwd=tmp_path, HYDRA_FULL_ERROR="1")):
        assert traced.returncode == 1
        assert "Traceback" in traced.stderr and "read_checkpoint" in traced.stderr
        assert traced.stderr.strip().splitlines()[-1].startswith(
            "ValueError: not a torchnav policy checkpoint")
