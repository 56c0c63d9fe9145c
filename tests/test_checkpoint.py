"""Checkpoints load as tensors and plain data only: a crafted pickle is refused by name
and its payload never runs; random bytes are named as not a checkpoint."""

import os

import pytest
import torch

from torchnav.policy.actor_critic import ActorCritic, PolicySpec
from torchnav.policy.checkpoint import load_actor_critic, read_checkpoint, rng_state, save_atomic


class _Payload:
    """Unpickling this creates a file: the attack a shared checkpoint could carry."""

    def __init__(self, marker: str):
        self.marker = marker

    def __reduce__(self):
        return (os.makedirs, (self.marker,))


def test_a_crafted_pickle_is_refused_and_its_payload_does_not_run(tmp_path):
    marker = tmp_path / "payload_ran"
    ac = ActorCritic(PolicySpec(network="semexp", pool=4))
    bad = tmp_path / "policy.pt"
    torch.save({"spec": ac.spec.as_dict(), "model": ac.state_dict(),
                "extra": _Payload(str(marker))}, bad)
    with pytest.raises(ValueError, match="policy.pt' is refused: it is not a torch file of "
                                         "tensors and plain data.*: it holds os.makedirs$"):
        load_actor_critic(bad)
    assert not marker.exists()
    noise = tmp_path / "noise.pt"
    noise.write_bytes(os.urandom(256))
    with pytest.raises(ValueError, match="noise.pt"):
        read_checkpoint(noise)


def test_a_training_checkpoint_is_plain_data_and_loads_safely(tmp_path):
    ac = ActorCritic(PolicySpec(network="semexp", pool=4))
    path = tmp_path / "checkpoint.pt"
    save_atomic({"spec": ac.spec.as_dict(), "model": ac.state_dict(), "rng": rng_state(),
                 "config": {"seed": 0, "train": {"lr": 1e-3}}}, path)
    ckpt = read_checkpoint(path)  # weights_only=True inside
    assert ckpt["rng"]["numpy"]["keys"].dtype == torch.int64 and ckpt["config"]["seed"] == 0
    assert load_actor_critic(path).spec == ac.spec


def test_a_file_that_is_no_policy_checkpoint_is_named(tmp_path):
    noise = tmp_path / "noise.pt"
    noise.write_bytes(os.urandom(256))
    with pytest.raises(ValueError, match=f"^not a torchnav policy checkpoint: {noise} "):
        load_actor_critic(noise)
    other = tmp_path / "other.pt"
    torch.save({"state_dict": {"w": torch.zeros(2)}}, other)  # another program's file
    with pytest.raises(ValueError, match=f"^not a torchnav policy checkpoint: {other} "):
        load_actor_critic(other)
    semexp, resnet = PolicySpec(network="semexp", pool=4), PolicySpec(network="resnet18", pool=4)
    torn = tmp_path / "torn.pt"  # a manifest whose weights are another network's
    save_atomic({"spec": resnet.as_dict(), "model": ActorCritic(semexp).state_dict()}, torn)
    with pytest.raises(ValueError, match="torn.pt .its weights do not fit the network its "
                                         "manifest names, network=resnet18, obs=compressed, "
                                         "action=continuous; Missing key"):
        load_actor_critic(torn)


def test_another_architecture_names_what_it_was_built_for(tmp_path):
    path = tmp_path / "policy.pt"
    ac = ActorCritic(PolicySpec(network="semexp", pool=4))
    save_atomic({"spec": ac.spec.as_dict(), "model": ac.state_dict()}, path)
    with pytest.raises(ValueError) as err:
        load_actor_critic(path, expect=PolicySpec(network="resnet18", pool=4))
    assert str(err.value) == (f"checkpoint={str(path)!r} was built for network=semexp, "
                              "obs=compressed, action=continuous; this run asks for "
                              "network=resnet18")
    assert load_actor_critic(path, expect=ac.spec).spec == ac.spec


def test_resume_refuses_a_checkpoint_of_another_network_before_writing(tmp_path):
    from torchnav.chains import policy_spec
    from torchnav.recipe_config import compose_config
    from torchnav.training import PPOTrainer

    tiny = ["network=semexp", "train.compile=false", "train.num_envs=2", "train.horizon=2",
            "train.num_scenes=1", "progress=false", "resume=true", f"out_dir={tmp_path}"]
    spec = policy_spec(compose_config("train_ppo", tiny))  # continuous, the default
    ckpt = tmp_path / "checkpoint.pt"
    save_atomic({"spec": spec.as_dict(), "model": ActorCritic(spec).state_dict()}, ckpt)
    with pytest.raises(ValueError, match="not a torchnav training checkpoint: .*no update"):
        PPOTrainer(compose_config("train_ppo", tiny))  # a policy.pt put in its place
    save_atomic({"spec": spec.as_dict(), "model": ActorCritic(spec).state_dict(), "update": {},
                 "rng": rng_state(), "iteration": 1, "frames": 4, "low_steps": 8,
                 "wall": 1.0}, ckpt)
    with pytest.raises(ValueError) as err:
        PPOTrainer(compose_config("train_ppo", tiny + ["action=discrete"]))
    assert str(err.value) == (f"checkpoint={str(ckpt)!r} was built for network=semexp, "
                              "obs=compressed, action=continuous; this run asks for "
                              "action=discrete")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checkpoint.pt", "lock"]  # no run file
