"""``RemappingMask``: a fresh map once the agent has stayed in a stair region.

The stair region is where the agent's floor height (``floor_height``, the elevation
Habitat's agent state also carries) differs from the height at which the current map
was started by more than ``tolerance`` (0.1 m, about half a stair riser). After
``patience`` consecutive steps in it, the ``SemanticMap`` before this transform
clears that env's map (a new one centred on the agent, at the new reference height),
so the storeys' maps do not overlap. On flat floor it never fires. Put it right after
``SemanticMap``; it writes ``map_cleared`` (bool) for the step it fired.

>>> from torchrl.envs import TransformedEnv, Compose
>>> from torchnav.sim.env import ObjectNavEnv
>>> from torchnav.sim.render_rgbd import RenderRGBD
>>> from torchnav.perception.semantic_map import SemanticMap
>>> env = TransformedEnv(ObjectNavEnv("val_mini"), Compose(
...     RenderRGBD(), SemanticMap(semantic_key="semantic_gt"), RemappingMask()))
>>> bool(env.rollout(5)["next", "map_cleared"].any())  # flat floor
False
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Categorical, Composite
from torchrl.envs.transforms import Compose, Transform

from torchnav import keys
from torchnav.perception.semantic_map import SemanticMap
from torchnav.reset_mask import reset_mask

MAP_CLEARED = "map_cleared"


class RemappingMask(Transform):
    """Clear the semantic map after ``patience`` steps on stairs; see the module doc."""

    def __init__(self, patience: int = 10, tolerance: float = 0.1):
        if patience < 1 or tolerance <= 0:
            raise ValueError(f"patience={patience} must be >= 1 and tolerance={tolerance} > 0")
        super().__init__(in_keys=[keys.FLOOR_HEIGHT], out_keys=[MAP_CLEARED])
        self.patience, self.tolerance = patience, tolerance
        self.reference: torch.Tensor | None = None
        self.count: torch.Tensor | None = None

    def _semantic_map(self) -> SemanticMap:
        chain = self.container.transform  # the originals (``parent`` holds clones)
        found = [t for t in (chain.transforms if isinstance(chain, Compose) else [chain])
                 if isinstance(t, SemanticMap)]
        if not found:
            raise ValueError("RemappingMask needs a SemanticMap before it in the chain")
        return found[-1]

    def _call(self, next_td: TensorDictBase) -> TensorDictBase:
        floor = next_td[keys.FLOOR_HEIGHT]
        on_stairs = (floor - self.reference).abs() > self.tolerance
        self.count = torch.where(on_stairs, self.count + 1, 0)
        clear = self.count >= self.patience
        if bool(clear.any()):
            sm = self._semantic_map()
            sm.clear(clear, next_td[keys.POSE][:, :2])
            local = next_td[keys.LOCAL_MAP].clone()
            local[clear] = 0.0
            next_td.set(keys.LOCAL_MAP, local)
            next_td.set(keys.MAP_ORIGIN, sm.window_origin())
            self.reference = torch.where(clear, floor, self.reference)
            self.count = torch.where(clear, 0, self.count)
        return next_td.set(MAP_CLEARED, clear)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
               ) -> TensorDictBase:
        floor = tensordict_reset[keys.FLOOR_HEIGHT]
        mask = reset_mask(tensordict, tensordict_reset)
        if self.reference is None or self.reference.shape != floor.shape:
            self.reference, self.count = floor.clone(), torch.zeros_like(floor, dtype=torch.long)
        self.reference = torch.where(mask, floor, self.reference)
        self.count = torch.where(mask, 0, self.count)
        return tensordict_reset.set(MAP_CLEARED, torch.zeros_like(mask))

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        observation_spec[MAP_CLEARED] = Categorical(2, observation_spec.shape, dtype=torch.bool,
                                                    device=observation_spec.device)
        return observation_spec
