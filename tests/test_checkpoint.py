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
                                         "tensors and plain data"):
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
