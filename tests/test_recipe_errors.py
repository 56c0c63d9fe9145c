"""A user's mistake in a recipe, ours or one hydra finds in an override, reads as one line
with exit status 2; debug=true or HYDRA_FULL_ERROR=1 shows the trace, and a bug keeps it."""

import os
import subprocess
import sys
import textwrap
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


HYDRA_REFUSED = {  # an override hydra refuses -> the one line it reads as
    "policy=nope": "error: policy='nope'; allowed: ['corner', 'corner_unexplored', "
                   "'frontier', 'frontier_farthest', 'frontier_nearest', 'random', 'rl']",
    "eval.nope=1": "error: Could not override 'eval.nope'; To append to your config use "
                   "+eval.nope=1; Key 'nope' is not in struct",
    "eval.num_envs=[1,2": "error: eval.num_envs=[1,2: no viable alternative at input "
                          "'[1,2'; See https://hydra.cc/docs/1.2/advanced/override_grammar/"
                          "basic for details",
    "eval.num_envs=": "error: eval.num_envs='' must be an int >= 1",  # hydra reads ''
}


@pytest.mark.parametrize("override", list(HYDRA_REFUSED))
def test_an_override_hydra_refuses_is_one_line_with_status_2(tmp_path, override):
    run = _recipe("evaluate", override, f"out_dir={tmp_path / 'out'}", cwd=tmp_path)
    assert (run.returncode, run.stderr.splitlines()) == (2, [HYDRA_REFUSED[override]])
    assert not (tmp_path / "out").exists()


def test_a_bug_keeps_its_trace_and_debug_traces_hydra_errors(tmp_path):
    recipe = tmp_path / "buggy.py"  # a recipe whose work has a bug
    recipe.write_text(textwrap.dedent("""\
        from torchnav.recipe_errors import recipe_main

        @recipe_main(config_path=None, config_name=None)
        def main(cfg):
            return {}["missing"]

        main()
        """))
    environ = {k: v for k, v in os.environ.items() if k != "HYDRA_FULL_ERROR"}
    environ.update(PYTHONPATH=str(ROOT))

    def buggy(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, str(recipe), *args], capture_output=True,
                              text=True, cwd=tmp_path, env=environ, timeout=60)

    bug = buggy()
    assert bug.returncode == 1 and "Traceback" in bug.stderr and "in main" in bug.stderr
    assert bug.stderr.strip().splitlines()[-1] == "KeyError: 'missing'"
    mistake = buggy("nope=1")
    assert (mistake.returncode, mistake.stderr.splitlines()) == (2, [
        "error: Could not override 'nope'; To append to your config use +nope=1; "
        "Key 'nope' is not in struct"])
    traced = buggy("nope=1", "debug=true")
    assert traced.returncode == 1 and "Traceback" in traced.stderr
    assert "hydra.errors.ConfigCompositionException: Could not override 'nope'" in (
        traced.stderr)
