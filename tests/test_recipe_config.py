"""The recipes' config trees: each lists its own groups, bad values are named before
anything is written, sweeps go under outputs/."""

import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from torchnav.evaluation import evaluate
from torchnav.recipe_config import CONF_DIR, check_config, compose_config
from torchnav.training import PPOTrainer

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("recipe, own, foreign", [
    ("evaluate", ["eval:", "policy:"], ["obs:", "action:", "experiment:", "train:"]),
    ("train_ppo", ["obs:", "action:", "experiment:", "train:"], ["policy:", "eval:"]),
])
def test_help_lists_the_recipes_own_groups_and_the_stage_groups(recipe, own, foreign):
    text = subprocess.run([sys.executable, str(ROOT / "recipes" / f"{recipe}.py"), "--help"],
                          capture_output=True, text=True, check=True).stdout
    groups = text.split("== Config ==")[0].splitlines()
    names = {line.split(" ")[0] for line in groups}
    assert set(own) | {"detector:", "mapping:", "enhance:"} <= names
    assert not set(foreign) & names


@pytest.mark.parametrize("recipe, override, message", [
    ("evaluate", "eval.num_episodes=two", "eval.num_episodes='two' must be an int >= 1"),
    ("evaluate", "eval.num_envs=-1", "eval.num_envs=-1 must be an int >= 1"),
    ("evaluate", "eval.replan=lazzy", "did you mean 'lazy'"),
    ("evaluate", "detector.name=gtt", "allowed: \\['gt'"),
    ("evaluate", "experiment=ppo_clip_0_2", "recipes/train_ppo.py experiment=ppo_clip_0_2"),
    ("train_ppo", "action.goal_distribution=betta", "did you mean 'beta'"),
    ("train_ppo", "train.horizon=0", "train.horizon=0 must be an int >= 1"),
    ("train_ppo", "train.num_envs=0", "train.num_envs=0 must be an int >= 1"),
    ("train_ppo", "train.workers=0", "train.workers=0 must be an int >= 1"),
    ("train_ppo", "train.workers=3", "multiple of train.workers=3"),
    ("train_ppo", "network.name=resnet", "did you mean 'resnet18'"),
])
def test_a_bad_value_is_named_with_its_allowed_values(recipe, override, message):
    with pytest.raises(ValueError, match=message):
        check_config(compose_config(recipe, [override]), recipe)


def test_nothing_is_written_before_the_config_is_checked(tmp_path):
    with pytest.raises(ValueError, match="eval.num_episodes"):
        evaluate(compose_config("evaluate", ["eval.num_episodes=two", f"out_dir={tmp_path}/e"]))
    with pytest.raises(ValueError, match="train.horizon"):
        PPOTrainer(compose_config("train_ppo", ["train.horizon=0", f"out_dir={tmp_path}/t"]))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("recipe", ["evaluate", "train_ppo"])
def test_sweeps_go_under_outputs(recipe):
    with initialize_config_dir(str(CONF_DIR / recipe), version_base=None):
        cfg = compose(recipe, return_hydra_config=True)
    assert cfg.hydra.sweep.dir.startswith("outputs/multirun/")
