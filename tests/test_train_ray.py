"""train.collector=ray: its config checks, and one PPO iteration whose batch two Ray actors
collect (skipped where ray is not installed)."""

import sys

import pytest
import torch

from torchnav.policy.checkpoint import read_checkpoint
from torchnav.recipe_config import check_config, compose_config
from torchnav.training import PPOTrainer

TINY = ["network=semexp", "progress=false", "threads=1", "train.num_envs=2",
        "train.horizon=2", "train.macro_steps=2", "train.max_steps=8", "train.num_scenes=1",
        "train.eval_every=0", "train.ppo.minibatch=2", "train.ppo.lr=1e-3",
        "train.compile=false", "train.collector=ray", "train.workers=2"]


@pytest.mark.parametrize("override, message", [
    ("train.collector=slurm", "train.collector='slurm'; allowed: \\['local', 'ray'\\]"),
    ("train.collector=rey", "did you mean 'ray'"),
    ("train.ray_address=6379", "train.ray_address=6379 must be null, auto or host:port"),
])
def test_a_bad_collector_is_named_with_its_allowed_values(override, message):
    with pytest.raises(ValueError, match=message):
        check_config(compose_config("train_ppo", [override]), "train_ppo")


def test_without_ray_the_collector_names_the_extra_to_install(tmp_path, monkeypatch):
    trainer = PPOTrainer(compose_config("train_ppo", [*TINY, f"out_dir={tmp_path}"]))
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails, as where it is absent
    with pytest.raises(ImportError, match=r"pip install torchnav\[ray\]"):
        trainer._collector()


def test_an_address_without_a_cluster_is_named(tmp_path, monkeypatch):
    pytest.importorskip("ray", reason="ray is not installed: pip install torchnav[ray]")
    from ray._private.services import find_gcs_addresses
    if find_gcs_addresses():
        pytest.skip("a Ray cluster runs on this machine: address=auto would join it")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    trainer = PPOTrainer(compose_config("train_ppo", [*TINY, "train.ray_address=auto",
                                                      f"out_dir={tmp_path}"]))
    with pytest.raises(ValueError, match="train.ray_address='auto': no Ray cluster to join"):
        trainer._collector()


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray of 2 CPUs, one per collector actor."""
    ray = pytest.importorskip("ray", reason="ray is not installed: pip install torchnav[ray]")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_one_iteration_on_two_ray_workers_updates_the_learner_and_the_workers(
        tmp_path, local_ray, monkeypatch):
    trainer = PPOTrainer(compose_config("train_ppo", [*TINY, "train.total_frames=4",
                                                      f"out_dir={tmp_path}"]))
    collector = trainer._collector()
    shutdown = collector.shutdown
    monkeypatch.setattr(trainer, "_collector", lambda: collector)
    monkeypatch.setattr(collector, "shutdown", lambda: None)  # keep the actors to ask them
    trainer.run()
    assert (trainer.iteration, trainer.frames) == (1, 4)  # 2 workers x 1 env x 2 goal steps
    assert trainer.low_steps > 0
    init = read_checkpoint(tmp_path / "policy_init.pt")["model"]
    learner = trainer.ac.state_dict()
    assert any(not torch.equal(init[k], learner[k]) for k in init)  # the update ran
    weights = trainer.ac.policy.state_dict()
    actors = collector.get_distant_attr("policy")
    assert len(actors) == 2
    for actor in actors:  # each actor holds the updated weights, sent after the update
        remote = actor.state_dict()
        assert remote.keys() == weights.keys()
        for k, v in remote.items():
            torch.testing.assert_close(v, weights[k], rtol=0, atol=0)
    shutdown()
