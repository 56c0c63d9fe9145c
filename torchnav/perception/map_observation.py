"""``MapObservation``: the policy's view of the map, in one of three encodings.

* ``"standard"``: ``map_std`` (24, M, M) float32: the local obstacle, explored, current
  and past channels, the same four of the global map max-pooled to M, then the 16
  semantic channels (SemExp's input);
* ``"height"``: the same stack with both obstacle channels replaced by the maximum
  point height above the floor over ``max_height`` (clipped to [0, 1]), for the
  study's height-map ablation (needs ``SemanticMap(height_map=True)``);
* ``"compressed"``: ``map_rgb`` (3, M, M) uint8, the local map as one RGB image
  (:mod:`torchnav.perception.map_rgb`): 8x fewer elements, every category recoverable.

Every mode also writes ``orientation``, the heading in 72 bins of 5 degrees; the goal
category is the env's ``goal_category`` entry, passed through untouched.
"""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from torchrl.data import Binary, Bounded, Composite
from torchrl.envs.transforms import Transform

from torchnav import keys
from torchnav.map_channels import FIRST_CATEGORY, NUM_POOLED, OBSTACLE
from torchnav.perception.map_rgb import encode_map_rgb

MODES = ("standard", "compressed", "height")
NUM_ORIENTATIONS = 72
NUM_STD_CHANNELS = 24


def orientation_bin(yaw: torch.Tensor) -> torch.Tensor:
    """Return the int64 bin (0..71, 5 degrees each, bin 0 starting at yaw 0) of ``yaw``."""
    turns = torch.remainder(yaw, 2 * math.pi) / (2 * math.pi)
    return (turns * NUM_ORIENTATIONS).long().clamp(0, NUM_ORIENTATIONS - 1)


class MapObservation(Transform):
    """Encode ``local_map`` / ``global_map`` for the policy; see the module doc.

    Args:
        mode: the encoding, one of ``"standard"`` (``map_std``), ``"compressed"``
            (``map_rgb``) or ``"height"`` (``map_std`` with heights in the obstacle
            channels; the chain's ``SemanticMap`` needs ``height_map=True``).
        max_height: metres above the floor that map to 1 in ``"height"`` mode (> 0; the
            default is the top of the obstacle band). Unused by the other modes.

    Examples:
        >>> from torchrl.envs import TransformedEnv, Compose
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> from torchnav.sim.render_rgbd import RenderRGBD
        >>> from torchnav.perception.semantic_map import SemanticMap
        >>> env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=1), Compose(
        ...     RenderRGBD(), SemanticMap(semantic_key="semantic_gt"),
        ...     MapObservation("compressed")))
        >>> td = env.reset()
        >>> td["map_rgb"].shape, td["orientation"].dtype
        (torch.Size([1, 3, 240, 240]), torch.int64)
        >>> MapObservation("standard")(td)["map_std"].shape  # outside an env
        torch.Size([1, 24, 240, 240])
    """

    def __init__(self, mode: str = "standard", max_height: float = 0.88):
        if mode not in MODES:
            raise ValueError(f"mode={mode!r} is unknown; allowed: {list(MODES)}")
        if max_height <= 0:
            raise ValueError(f"max_height={max_height} must be > 0")
        ins = [keys.LOCAL_MAP, keys.GLOBAL_MAP, keys.POSE]
        if mode == "height":
            ins.append(keys.HEIGHT_MAP)
        self.out_key = keys.MAP_RGB if mode == "compressed" else keys.MAP_STD
        super().__init__(in_keys=ins, out_keys=[self.out_key, keys.ORIENTATION])
        self.mode, self.max_height = mode, max_height

    def _encode(self, td: TensorDictBase) -> TensorDictBase:
        local = td.get(keys.LOCAL_MAP)
        if self.mode == "compressed":
            td.set(keys.MAP_RGB, encode_map_rgb(local))
        else:
            glob = td.get(keys.GLOBAL_MAP)
            own, cats = local[:, :FIRST_CATEGORY], local[:, FIRST_CATEGORY:]
            stack = torch.cat([own, glob, cats], 1).float()
            if self.mode == "height":
                hm = (td.get(keys.HEIGHT_MAP) / self.max_height).clamp(0, 1)
                stack[:, OBSTACLE], stack[:, NUM_POOLED + OBSTACLE] = hm[:, 0], hm[:, 1]
            td.set(keys.MAP_STD, stack)
        td.set(keys.ORIENTATION, orientation_bin(td.get(keys.POSE)[..., 2]))
        return td

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        return self._encode(next_tensordict)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Encode a tensordict outside an env (e.g. for a policy of another encoding)."""
        return self._encode(tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        return self._encode(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        if self.mode == "height" and keys.HEIGHT_MAP not in observation_spec:
            raise ValueError("mode='height' needs the height_map entry: build the chain with "
                             "SemanticMap(height_map=True)")
        b, dev = observation_spec.shape, observation_spec.device
        m = observation_spec[keys.LOCAL_MAP].shape[-1]
        if self.mode == "compressed":
            observation_spec[keys.MAP_RGB] = Bounded(0, 255, (*b, 3, m, m), dtype=torch.uint8,
                                                     device=dev)
        elif self.mode == "standard":  # 0/1 cells: a Binary spec, bounds free of memory
            observation_spec[keys.MAP_STD] = Binary(m, (*b, NUM_STD_CHANNELS, m, m),
                                                    device=dev, dtype=torch.float32)
        else:  # heights in [0, 1]: per-element bounds (the height ablation only)
            observation_spec[keys.MAP_STD] = Bounded(0.0, 1.0, (*b, NUM_STD_CHANNELS, m, m),
                                                     device=dev)
        observation_spec[keys.ORIENTATION] = Bounded(0, NUM_ORIENTATIONS - 1, b,
                                                     dtype=torch.int64, device=dev)
        return observation_spec
