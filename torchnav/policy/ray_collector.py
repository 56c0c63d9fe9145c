"""``ray_collector``: training collection over Ray actors, on one machine or a cluster.

TorchRL's ``RayCollector`` runs one :class:`SeededCollector` per worker as a Ray actor
(one CPU each) and stacks their batches, as a ``MultiSyncCollector`` does: a batch of
``workers`` x envs per worker x horizon frames. The learner sends its weights to the
actors with ``update_policy_weights_()`` after each update, as with the local collectors.
Ray is an optional dependency (``pip install torchnav[ray]``); ``docs/training.md`` gives
the commands that start a cluster.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch
from torch import nn
from torchrl.collectors import Collector
from torchrl.envs import EnvBase

ENDLESS = 2**62  # RayCollector stops at total_frames (it reads -1 as zero): the trainer stops


class SeededCollector(Collector):
    """A ``Collector`` whose ``set_seed`` also seeds its process's torch and numpy RNGs,
    as a ``MultiSyncCollector`` worker does, so a Ray worker draws its actions from
    (seed, iteration) and a run repeats; its repr is one line, as Ray prefixes every
    line an actor logs with it."""

    def __repr__(self) -> str:
        return f"SeededCollector(worker={self.worker_idx})"

    def set_seed(self, seed: int, static_seed: bool = False) -> int:
        out = super().set_seed(seed, static_seed=static_seed)
        torch.manual_seed(seed)
        np.random.seed(seed % 2**32)
        return out


def ray_collector(make_env: Callable[[], EnvBase], policy: nn.Module, *, workers: int,
                  frames_per_batch: int, address: str | None = None,
                  reset_at_each_iter: bool = False, **collector_kwargs):
    """Return a synchronous TorchRL ``RayCollector`` of ``workers`` Ray actors, each a
    :class:`SeededCollector` over ``make_env()`` with a copy of ``policy``, yielding
    endless batches of ``frames_per_batch`` frames (each actor ``frames_per_batch //
    workers``) stacked to ``workers`` x (envs per worker) x horizon.

    Args:
        make_env: builds one worker's (batched) env; pickled to the actors, so every
            machine of the cluster needs torchnav installed.
        policy: the learner's policy module; its weights reach the actors at the start
            and with each ``update_policy_weights_()``.
        workers: the number of Ray actors (one CPU each).
        frames_per_batch: frames of one batch, all workers together.
        address: the Ray cluster to join (``"auto"``: the one ``ray start`` runs on this
            machine; ``"host:port"``); None starts a local Ray on this machine, or uses the
            one this process has already initialized.
        reset_at_each_iter: every env starts a fresh episode with each batch.
        collector_kwargs: further keyword arguments of each actor's ``Collector``.

    Raises:
        ImportError: ray is not installed, with the command that installs it.
        ValueError: no Ray cluster runs at ``address``.

    Example (needs a Ray cluster; ``tests/test_train_ray.py`` runs it on a local one)::

        ray.init(num_cpus=2, include_dashboard=False)
        col = ray_collector(make_env, policy, workers=2, frames_per_batch=8,
                            reset_at_each_iter=True)
        next(iter(col)).shape  # torch.Size([2, 1, 4]): 2 workers x 1 env x 4 steps
    """
    try:
        import ray  # noqa: F401
    except ImportError as e:
        raise ImportError("train.collector=ray needs the ray package: "
                          "pip install torchnav[ray]") from e
    from torchrl.collectors.distributed import RayCollector
    from torchrl.collectors.distributed.ray import DEFAULT_RAY_INIT_CONFIG

    try:
        collector = RayCollector(
            [make_env] * workers, policy, collector_class=SeededCollector,
            collector_kwargs=collector_kwargs, remote_configs={"num_cpus": 1},
            ray_init_config={**DEFAULT_RAY_INIT_CONFIG, "address": address},
            frames_per_batch=frames_per_batch, total_frames=ENDLESS, sync=True,
            reset_at_each_iter=reset_at_each_iter)
    except ConnectionError as e:  # ray.init found no cluster at the address
        raise ValueError(f"train.ray_address={address!r}: no Ray cluster to join ({e}); "
                         "start one with `ray start --head` (docs/training.md), or pass "
                         "train.ray_address=null for a local Ray") from e
    collector.update_policy_weights_()  # the actors join the weight sync before collecting
    return collector
