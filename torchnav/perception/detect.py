"""``Detect``: the detector stage, rgb (+ depth, ground truth) -> ``semantic``.

The backend is chosen by name (``"gt"``, ``"noisy"``, ``"learned"``, ``"maskrcnn"``,
``"yolo"``, ``"rfdetr"``; keyword options go to its constructor) or given as a
:class:`~torchnav.perception.detector.Detector` instance. Backends live in their own
modules and are imported only when asked for, so a new one is one line in
:data:`BACKENDS`.
"""

from __future__ import annotations

import importlib

import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite
from torchrl.envs.transforms import Transform

from torchnav import keys
from torchnav.categories import BACKGROUND
from torchnav.perception.detector import Detector

BACKENDS: dict[str, str] = {
    "gt": "torchnav.perception.detector:GroundTruthDetector",
    "noisy": "torchnav.perception.noisy_detector:NoisyDetector",
    "learned": "torchnav.perception.learned_detector:LearnedDetector",
    "maskrcnn": "torchnav.perception.maskrcnn_detector:MaskRCNNDetector",
    "yolo": "torchnav.perception.yolo_detector:YoloDetector",
    "rfdetr": "torchnav.perception.rfdetr_detector:RFDETRDetector",
}


def backend_class(backend: str) -> type[Detector]:
    """Return the class registered under ``backend`` (its module imported on first use).

    >>> backend_class("noisy").in_keys
    ('semantic_gt', 'instance_gt', 'depth')
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend={backend!r} is unknown; allowed: {sorted(BACKENDS)}")
    module, name = BACKENDS[backend].split(":")
    return getattr(importlib.import_module(module), name)


def make_detector(backend: str, **options) -> Detector:
    """Return the backend registered under ``backend``, built with ``options``."""
    return backend_class(backend)(**options)


class Detect(Transform):
    """Run a detector backend on every reset and step; write ``semantic`` (B, H, W).

    Args:
        backend: a name in :data:`BACKENDS` or a :class:`Detector` instance; its
            ``in_keys`` are the transform's.
        out_key: the entry written, (B, H, W) int64 category ids.
        **options: constructor options of a named backend (none for an instance).

    Examples:
        >>> from torchrl.envs import TransformedEnv, Compose
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> from torchnav.sim.render_rgbd import RenderRGBD
        >>> env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2),
        ...                      Compose(RenderRGBD(), Detect("noisy", seed=1)))
        >>> env.reset()["semantic"].shape
        torch.Size([2, 120, 160])
    """

    def __init__(self, backend: str | Detector = "gt", out_key: str = keys.SEMANTIC,
                 **options):
        if isinstance(backend, Detector):
            if options:
                raise ValueError(f"options={sorted(options)}: only a backend name takes options")
            detector = backend
        else:
            detector = make_detector(backend, **options)
        super().__init__(in_keys=list(detector.in_keys), out_keys=[out_key])
        self.detector = detector

    def _detect(self, td: TensorDictBase) -> TensorDictBase:
        with torch.no_grad():
            sem = self.detector(*(td.get(k) for k in self.in_keys))
        td.set(self.out_keys[0], sem)
        return td

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        return self._detect(next_tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        return self._detect(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        b = observation_spec.shape
        h, w = observation_spec[keys.DEPTH].shape[len(b):len(b) + 2]  # rgb may be absent
        observation_spec[self.out_keys[0]] = Bounded(0, BACKGROUND, (*b, h, w), dtype=torch.int64,
                                                     device=observation_spec.device)
        return observation_spec
