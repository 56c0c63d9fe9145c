"""``RemappingMask``: a fresh map once the agent has stayed in a stair region.

The stair region is where the agent's floor height (``floor_height``, the elevation
Habitat's agent state also carries) differs from the height at which the current map
was started by more than ``tolerance`` (0.1 m, about half a stair riser). After
``patience`` consecutive steps in it, the transform writes ``map_cleared`` (B,) bool
for that env, and the ``SemanticMap`` after it in the chain starts a new map centred
on the agent (at the new reference height), so the storeys' maps do not overlap. The
two talk only through that key. On flat floor it never fires. Put it right before
``SemanticMap``.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Categorical, Composite

from torchnav import keys
from torchnav.reset_mask import reset_mask
from torchnav.stateful import StatefulTransform


class RemappingMask(StatefulTransform):
    """Mark the map for clearing after ``patience`` steps on stairs; see the module doc.

    Args:
        patience: consecutive low-level steps in a stair region before the map is cleared.
        tolerance: floor-height difference (m) from the map's reference that counts as
            a stair region.

    Per-env state (buffers): ``reference`` (B,) the floor height at which the current
    map was started, ``count`` (B,) consecutive steps spent in a stair region.

    Examples:
        >>> from torchrl.envs import TransformedEnv, Compose
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> from torchnav.sim.render_rgbd import RenderRGBD
        >>> from torchnav.perception.semantic_map import SemanticMap
        >>> env = TransformedEnv(ObjectNavEnv("val_mini"), Compose(
        ...     RenderRGBD(), RemappingMask(), SemanticMap(semantic_key="semantic_gt")))
        >>> bool(env.rollout(5)["next", "map_cleared"].any())  # flat floor
        False
    """

    def __init__(self, patience: int = 10, tolerance: float = 0.1):
        if patience < 1 or tolerance <= 0:
            raise ValueError(f"patience={patience} must be >= 1 and tolerance={tolerance} > 0")
        super().__init__(in_keys=[keys.FLOOR_HEIGHT], out_keys=[keys.MAP_CLEARED])
        self.patience, self.tolerance = patience, tolerance
        self.register_buffer("reference", None)
        self.register_buffer("count", None)

    def _call(self, next_td: TensorDictBase) -> TensorDictBase:
        floor = next_td[keys.FLOOR_HEIGHT]
        on_stairs = (floor - self.reference).abs() > self.tolerance
        count = torch.where(on_stairs, self.count + 1, 0)
        clear = count >= self.patience
        self.reference = torch.where(clear, floor, self.reference)
        self.count = torch.where(clear, 0, count)
        return next_td.set(keys.MAP_CLEARED, clear)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        floor = tensordict_reset[keys.FLOOR_HEIGHT]
        mask = reset_mask(tensordict, tensordict_reset)
        if self.reference is None or self.reference.shape != floor.shape:
            self.reference, self.count = floor.clone(), torch.zeros_like(floor, dtype=torch.long)
        self.reference = torch.where(mask, floor, self.reference)
        self.count = torch.where(mask, 0, self.count)
        return tensordict_reset.set(keys.MAP_CLEARED, torch.zeros_like(mask))

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        observation_spec[keys.MAP_CLEARED] = Categorical(
            2, observation_spec.shape, dtype=torch.bool, device=observation_spec.device)
        return observation_spec
