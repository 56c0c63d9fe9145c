"""Training checkpoints: atomic writes, RNG seeds and state, and loading a policy by its spec.

A checkpoint is a dict with ``spec`` (:meth:`PolicySpec.as_dict`: the manifest, plain
data naming the network the weights were built for) and ``model`` (the actor-critic's
state dict), plus, for a training run, the optimizer, schedule, RNG
states and counters: tensors and plain data only, so it loads with
``torch.load(weights_only=True)``. A file holding any other pickled object (which could
run code when loaded) is refused by name without being unpickled past that object.
:func:`load_actor_critic` refuses a file whose network differs from the one asked for,
naming the fields (:func:`check_spec`); a file that is no torchnav checkpoint (random
bytes, another program's torch file, weights that do not fit their manifest) is named
as such instead of surfacing as an unpickling or state-dict error.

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
import re
import zipfile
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


def seed_all(seed: int) -> None:
    """Seed the torch, numpy and Python RNGs with a run's ``seed``.

    >>> seed_all(3); a = (torch.rand(1), np.random.rand(), random.random())
    >>> seed_all(3); a == (torch.rand(1), np.random.rand(), random.random())
    True
    """
    torch.manual_seed(seed)
    np.random.seed(seed)
    random.seed(seed)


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


def read_checkpoint(path: str | Path, mmap: bool = False) -> dict:
    """Return the checkpoint dict at ``path`` (with a clear error if it is not one).
    ``mmap=True`` maps its tensors instead of reading them, for a reader of one counter of
    a 1 GB training checkpoint (the study's status); a trainer must not keep mapped
    tensors, which would hold the replaced file on disk until it ends."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint={str(path)!r}: no such file")
    if not zipfile.is_zipfile(path):  # torch.save writes a zip archive; noise is none
        raise ValueError(f"not a torchnav policy checkpoint: {path} (not a torch file)")
    try:
        ckpt = torch.load(path, map_location="cpu", weights_only=True, mmap=mmap)
    except pickle.UnpicklingError as e:
        found = re.search(r"(?:unsupported GLOBAL|Unsupported global: GLOBAL) (\S+)", str(e))
        what = f"it holds {found.group(1)}" if found else "torch refused a pickled object"
        raise ValueError(f"checkpoint={str(path)!r} is refused: it is not a torch file of "
                         "tensors and plain data (torchnav checkpoints are; a file holding "
                         f"other pickled objects could run code when loaded): {what}") from None
    except (RuntimeError, EOFError) as e:
        raise ValueError(f"not a torchnav policy checkpoint: {path} "
                         f"({str(e).splitlines()[0]})") from None
    if not isinstance(ckpt, dict) or not isinstance(ckpt.get("spec"), dict) or not \
            isinstance(ckpt.get("model"), dict):
        raise ValueError(f"not a torchnav policy checkpoint: {path} (it needs a 'spec' "
                         "manifest and 'model' weights)")
    return ckpt


def stored_spec(ckpt: dict, path: str | Path) -> PolicySpec:
    """Return the :class:`PolicySpec` a checkpoint's manifest names (a field newer than
    the file takes its default)."""
    try:
        return PolicySpec(**{**PolicySpec().as_dict(), **ckpt["spec"]})
    except (TypeError, ValueError) as e:
        raise ValueError(f"not a torchnav policy checkpoint: {path} (its manifest is "
                         f"unreadable: {e})") from None


def check_spec(stored: PolicySpec, expect: PolicySpec, path: str | Path) -> None:
    """Raise ``ValueError`` if the checkpoint at ``path`` (network ``stored``) is not the
    network ``expect`` a run asks for, naming what it was built for and what differs.

    >>> check_spec(PolicySpec(network="semexp"), PolicySpec(), "policy.pt")
    Traceback (most recent call last):
    ...
    ValueError: checkpoint='policy.pt' was built for network=semexp, obs=compressed, \
action=continuous; this run asks for network=resnet18
    """
    bad = expect.mismatch(stored.as_dict())
    if bad:
        have, want = stored.as_dict(), expect.as_dict()
        shown = ["network", "obs", "action"] + [k for k in bad
                                                if k not in ("network", "obs", "action")]
        built = ", ".join(f"{k}={have[k]}" for k in shown)
        asks = ", ".join(f"{k}={want[k]}" for k in bad)
        raise ValueError(f"checkpoint={str(path)!r} was built for {built}; this run asks "
                         f"for {asks}")


def load_weights(ac: ActorCritic, ckpt: dict, path: str | Path) -> None:
    """Load a checkpoint's ``model`` into ``ac``; weights that do not fit name the file."""
    try:
        ac.load_state_dict(ckpt["model"])
    except RuntimeError as e:
        s = ac.spec
        raise ValueError(f"not a torchnav policy checkpoint: {path} (its weights do not fit "
                         f"the network its manifest names, network={s.network}, obs={s.obs}, "
                         f"action={s.action}; {_first_problem(e)})") from None


def _first_problem(error: RuntimeError) -> str:
    """Return the first detail line of a ``load_state_dict`` error, shortened."""
    lines = [x.strip() for x in str(error).splitlines() if x.strip()]
    detail = lines[1] if len(lines) > 1 else lines[0]
    return detail if len(detail) <= 160 else detail[:157] + "..."


def load_actor_critic(path: str | Path, expect: PolicySpec | None = None) -> ActorCritic:
    """Return the actor-critic stored at ``path``; with ``expect``, its spec must match."""
    ckpt = read_checkpoint(path)
    spec = stored_spec(ckpt, path)
    if expect is not None:
        check_spec(spec, expect, path)
    ac = ActorCritic(spec)
    load_weights(ac, ckpt, path)
    return ac
