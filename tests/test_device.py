"""The ``device`` option: validation, and the CPU chain it builds keeps today's records.

The GPU path itself is the same code on another device; what differs there is the
planner's solver, so the chain is also run with the torch solver on the CPU."""

import tempfile

import pytest
import torch

from torchnav.chains import NavigationOptions, goal_policy, navigation_env, torch_device
from torchnav.env_layers import transforms_of
from torchnav.eval.runner import run_episodes
from torchnav.evaluation import evaluate
from torchnav.nav.local_planner import LocalPlanner
from torchnav.recipe_config import check_config, compose_config
from torchnav.training import PPOTrainer, training_env_options

TINY = ["eval.num_episodes=2", "eval.num_envs=2", "threads=1", "eval.macro_steps=5",
        "eval.max_steps=40", "progress=false"]


@pytest.mark.parametrize("recipe", ["evaluate", "train_ppo"])
def test_an_unknown_device_is_named(recipe):
    with pytest.raises(ValueError, match=r"device='tpu'; allowed: \['auto', 'cpu', 'cuda'\]"):
        check_config(compose_config(recipe, ["device=tpu"]), recipe)


def test_cuda_without_a_gpu_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    with pytest.raises(ValueError, match="device='cuda' but this torch sees no CUDA GPU"):
        check_config(compose_config("evaluate", ["device=cuda"]), "evaluate")
    assert torch_device("auto") == torch.device("cpu")  # auto falls back


def test_navigation_options_name_a_bad_device():
    with pytest.raises(ValueError, match="device='gpu'; allowed"):
        NavigationOptions(device="gpu")


def test_device_cpu_gives_the_records_of_before():
    """Two short val_mini episodes: the records main gave before the option existed."""
    cfg = compose_config("evaluate", [*TINY, "device=cpu", f"out_dir={tempfile.mkdtemp()}"])
    result = evaluate(cfg)
    recs = result.records
    got = [(r["episode_id"], r["steps"], r["failure"], r["path_length"], r["spl"], r["dts"])
           for r in recs]
    assert got == [("val-0000", 40, "goal_never_seen", 3.7500009536743164, 0.0,
                    8.11246109008789),
                   ("val-0200", 40, "goal_never_seen", 5.499997138977051, 0.0,
                    4.513728141784668)]  # the second house's first (capped runs: f3b5c80)
    assert '"device"' not in (result.out_dir / "config.json").read_text()  # resumable as before


def test_the_torch_solver_takes_the_same_steps_on_the_cpu():
    """The accelerator's planner path (torch relaxation) run on the CPU: same traces."""
    traces = {}
    for solver in ("numba", "torch"):
        env = navigation_env(NavigationOptions("val_mini", num_envs=2, macro_steps=5,
                                               max_steps=40, device="cpu"))
        transforms_of(env, LocalPlanner)[0].solver = solver
        traces[solver] = run_episodes(env, goal_policy("frontier"), 2, progress=False)
    for a, b in zip(traces["numba"], traces["torch"], strict=True):
        assert (a.num_steps, a.success) == (b.num_steps, b.success)
        assert torch.equal(a.path_length, b.path_length)
        assert torch.equal(a.distance, b.distance)


def test_the_trainer_puts_its_network_on_the_device_and_stores_no_cpu_entry(tmp_path):
    tiny = ["network=semexp", "train.compile=false", "train.num_envs=2", "train.horizon=2",
            "train.macro_steps=2", "train.max_steps=8", "train.num_scenes=1",
            "train.eval_every=0", "train.total_frames=8", "progress=false", "threads=1",
            "device=auto", f"out_dir={tmp_path}"]
    trainer = PPOTrainer(compose_config("train_ppo", tiny))
    want = torch_device("auto")
    assert {p.device for p in trainer.ac.parameters()} == {want}
    assert training_env_options(trainer.cfg)[0].device == "auto"  # the envs follow
    assert ('"device"' in (tmp_path / "config.json").read_text()) == (want.type != "cpu")
