"""``RenderRGBD``: the sensor-rendering stage as a TorchRL transform.

It reads the true camera state and the scene tensors of the ObjectNavEnv it sits on
and writes ``rgb``, ``depth``, ``semantic_gt`` and ``instance_gt`` at reset and at
every step (``rgb`` only where asked for: a chain whose stages read no colour image
renders none). Optional noise: multiplicative Gaussian depth noise (``depth_noise_std``
times the depth) and additive Gaussian RGB noise (``rgb_noise_std`` in 0..255 units).
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite
from torchrl.envs.transforms import Transform

from torchnav import keys
from torchnav.categories import BACKGROUND
from torchnav.sim.camera import Camera
from torchnav.sim.renderer import Renderer, RenderSettings


class RenderRGBD(Transform):
    """Render the agent's RGB-D camera and ground-truth labels (batched, any device).

    Args:
        camera: the agent's camera (image size, field of view, mounting, depth range).
        settings: renderer options (candidates, pass sizes, out-of-range depth).
        compile: if True, ``torch.compile`` the renderer's stages.
        rgb: render and write ``rgb`` (False: depth and labels only, the same values,
            faster).
        depth_noise_std: std of the multiplicative Gaussian depth noise, as a fraction of
            the depth (>= 0; noisy depths are clipped to the camera's range).
        rgb_noise_std: std of the additive Gaussian RGB noise in 0..255 units (>= 0).
        seed: seed of the noise generator.

    Examples:
        >>> from torchrl.envs import TransformedEnv
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2), RenderRGBD())
        >>> env.reset()["rgb"].shape
        torch.Size([2, 120, 160, 3])
        >>> bare = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2), RenderRGBD(rgb=False))
        >>> "rgb" in bare.reset().keys(), "rgb" in bare.observation_spec.keys()
        (False, False)
    """

    def __init__(self, camera: Camera = Camera(), settings: RenderSettings = RenderSettings(),
                 compile: bool = False, depth_noise_std: float = 0.0, rgb_noise_std: float = 0.0,
                 seed: int = 0, rgb: bool = True):
        super().__init__(in_keys=[], out_keys=[keys.RGB] * rgb + [keys.DEPTH, keys.SEMANTIC_GT,
                                                                  keys.INSTANCE_GT])
        if depth_noise_std < 0 or rgb_noise_std < 0:
            raise ValueError(f"depth_noise_std={depth_noise_std}, rgb_noise_std={rgb_noise_std}"
                             ": noise levels must be >= 0")
        if rgb_noise_std > 0 and not rgb:
            raise ValueError(f"rgb_noise_std={rgb_noise_std} with rgb=False: no colour image "
                             "to add noise to")
        self.camera, self.settings = camera, settings
        self.renderer = Renderer(camera, settings, compile, rgb)
        self.depth_noise_std, self.rgb_noise_std = depth_noise_std, rgb_noise_std
        self._seed = seed
        self._gen: torch.Generator | None = None

    def clone(self) -> RenderRGBD:
        twin = super().clone()
        if self._gen is not None:  # the copy draws its own noise, from the same state
            twin._gen = torch.Generator(device=self._gen.device)
            twin._gen.set_state(self._gen.get_state())
        return twin

    def get_extra_state(self) -> dict:
        return {} if self._gen is None else {"noise_rng": self._gen.get_state(),
                                             "device": str(self._gen.device)}

    def set_extra_state(self, state: dict) -> None:
        if state:
            self._gen = torch.Generator(device=state["device"])
            self._gen.set_state(state["noise_rng"])

    def _base(self):
        parent = self.parent
        if parent is None:
            raise RuntimeError("RenderRGBD must sit in a TransformedEnv over an ObjectNavEnv")
        return parent.base_env

    def _noise(self, like: torch.Tensor) -> torch.Tensor:
        if self._gen is None or self._gen.device != like.device:
            self._gen = torch.Generator(device=like.device).manual_seed(self._seed)
        return torch.randn(like.shape, generator=self._gen, device=like.device)

    def _render(self, td: TensorDictBase) -> TensorDictBase:
        env = self._base()
        pose, floor_z, storey = env.camera_state()
        out = self.renderer(env.scene_batch, pose, floor_z + self.camera.mount_height, storey)
        depth, rgb = out["depth"], out.get("rgb")
        if self.depth_noise_std > 0:
            valid = depth > 0
            noisy = depth * (1 + self.depth_noise_std * self._noise(depth))
            noisy = noisy.clamp(self.camera.min_depth, self.camera.max_depth)
            depth = torch.where(valid, noisy, depth)
        if rgb is not None and self.rgb_noise_std > 0:
            noisy = rgb.float() + self.rgb_noise_std * self._noise(rgb.float())
            rgb = noisy.round().clamp(0, 255).to(torch.uint8)
        if rgb is not None:
            td.set(keys.RGB, rgb)
        td.set(keys.DEPTH, depth)
        td.set(keys.SEMANTIC_GT, out["semantic_gt"])
        td.set(keys.INSTANCE_GT, out["instance_gt"])
        return td

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        return self._render(next_tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        return self._render(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        b = observation_spec.shape
        h, w = self.camera.height, self.camera.width
        dev = observation_spec.device
        low = self.camera.min_depth if self.settings.depth_out_of_range == "clip" else 0.0
        if self.renderer.rgb:
            observation_spec[keys.RGB] = Bounded(0, 255, (*b, h, w, 3), dtype=torch.uint8,
                                                 device=dev)
        observation_spec[keys.DEPTH] = Bounded(low, self.camera.max_depth, (*b, h, w, 1),
                                               device=dev)
        observation_spec[keys.SEMANTIC_GT] = Bounded(0, BACKGROUND, (*b, h, w),
                                                     dtype=torch.int64, device=dev)
        # Bounded, not Unbounded: an integer Unbounded spec keeps bounds per env and pixel
        observation_spec[keys.INSTANCE_GT] = Bounded(0, torch.iinfo(torch.int64).max,
                                                     (*b, h, w), dtype=torch.int64, device=dev)
        return observation_spec
