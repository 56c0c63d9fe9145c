"""Training checkpoints: atomic writes, RNG state, and loading a policy by its spec.

A checkpoint is a dict with ``spec`` (:meth:`PolicySpec.as_dict`) and ``model`` (the
actor-critic's state dict), plus, for a training run, the optimizer, schedule, RNG
states and counters: tensors and plain data only, so it loads with
``torch.load(weights_only=True)``. A file holding any other pickled object (which could
run code when loaded) is refused by name without being unpickled past that object.
:func:`load_actor_critic` refuses a file whose network differs from the one asked for,
naming the fields.

>>> import tempfile, pathlib
>>> from torchnav.policy.actor_critic import ActorCritic, PolicySpec
>>> ac = ActorCritic(PolicySpec(network="semexp", pool=1))
>>> path = pathlib.Path(tempfile.mkdtemp()) / "policy.pt"
>>> save_atomic({"spec": ac.spec.as_dict(), "model": ac.state_dict()}, path)
>>> load_actor_critic(path).spec == ac.spec
True
"""

from __future__ import annotations

import os
import pickle
import random
from pathlib import Path

import numpy as np
import torch

from torchnav.policy.actor_critic import ActorCritic, PolicySpec


def save_atomic(obj: dict, path: str | Path) -> None:
    """Write ``obj`` with ``torch.save`` so that ``path`` is never half written."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def rng_state() -> dict:
    """Return the torch, numpy and Python RNG states, as tensors and plain data.

    >>> state = rng_state()
    >>> a = np.random.rand(); set_rng_state(state); a == np.random.rand()
    True
    """
    kind, keys, pos, has_gauss, gauss = np.random.get_state()
    return {"torch": torch.get_rng_state(),
            "numpy": {"kind": kind, "keys": torch.from_numpy(keys.astype(np.int64)),
                      "pos": int(pos), "has_gauss": int(has_gauss), "gauss": float(gauss)},
            "python": random.getstate()}


def set_rng_state(state: dict) -> None:
    """Restore the states :func:`rng_state` returned."""
    torch.set_rng_state(state["torch"])
    n = state["numpy"]
    np.random.set_state((n["kind"], n["keys"].numpy().astype(np.uint32), n["pos"],
                         n["has_gauss"], n["gauss"]))
    random.setstate(state["python"])


def read_checkpoint(path: str | Path) -> dict:
    """Return the checkpoint dict at ``path`` (with a clear error if it is not one)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint={str(path)!r}: no such file")
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as e:
        raise ValueError(f"checkpoint={str(path)!r} is refused: it is not a torch file of "
                         "tensors and plain data (torchnav checkpoints are; a file holding "
                         "other pickled objects could run code when loaded). Torch said: "
                         f"{str(e).splitlines()[0]}") from None
    except (RuntimeError, EOFError) as e:
        raise ValueError(f"checkpoint={str(path)!r} is not a torch checkpoint file "
                         f"({str(e).splitlines()[0]})") from None
    if not isinstance(ckpt, dict) or "spec" not in ckpt or "model" not in ckpt:
        raise ValueError(f"checkpoint={str(path)!r} is not a torchnav policy checkpoint "
                         "(it needs 'spec' and 'model' entries)")
    return ckpt


def load_actor_critic(path: str | Path, expect: PolicySpec | None = None) -> ActorCritic:
    """Return the actor-critic stored at ``path``; with ``expect``, its spec must match."""
    ckpt = read_checkpoint(path)
    stored = {**PolicySpec().as_dict(), **ckpt["spec"]}  # a field newer than the file: default
    if expect is not None:
        bad = expect.mismatch(stored)
        if bad:
            got = ", ".join(f"{k}={stored[k]!r} (asked {getattr(expect, k)!r})" for k in bad)
            raise ValueError(f"checkpoint={str(path)!r} holds another network: {got}")
    ac = ActorCritic(PolicySpec(**stored))  # the spec makes candidates tuples again
    ac.load_state_dict(ckpt["model"])
    return ac
