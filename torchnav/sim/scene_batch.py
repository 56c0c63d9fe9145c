"""Houses as padded torch tensors, one slot per env, for batched rendering."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np
import torch

from torchnav.sim.scene import House

PAD = 2  # primitive kind of an empty slot entry (never hit)
MAX_HOLES = 2
MAX_STOREYS = 2
# the renderer packs texture, semantic and instance into one float32, exact below 2^24
LABEL_LIMITS = {"texture": 8, "semantic": 32, "instance": 2 ** 24 // (8 * 32)}


@dataclass(frozen=True)
class SceneBatch:
    """Per-env scene tensors, padded to ``P`` prisms (kind == PAD marks padding).

    Attributes:
        box: (B, P, 4) float32 footprint cx, cy, hx, hy, metres.
        z: (B, P, 2) float32 height range z0, z1, metres.
        kind: (B, P) int64 ``BOX``, ``CYLINDER`` or ``PAD``.
        color: (B, P, 3) float32 RGB in [0, 1].
        texture: (B, P) int64 texture ids.
        texture_scale: (B, P) float32 metres per pattern period.
        semantic: (B, P) int64 category ids.
        instance: (B, P) int64 instance ids (0: structure).
        holes: (B, MAX_HOLES, 4) float32 stairwell openings (x0, y0, x1, y1); an empty
            entry is (1, 1, 0, 0).
        storey_z: (B, MAX_STOREYS, 2) float32 floor and ceiling height per storey.
        building_z: (B, 2) float32 lowest floor and highest ceiling.

    Examples:
        >>> import torch
        >>> from torchnav.sim.house import generate_house
        >>> sb = SceneBatch.empty(2, 64, torch.device("cpu"))
        >>> sb = sb.write(torch.tensor([1]), [generate_house(3)])
        >>> bool(sb.kind[1, 0] != PAD), bool(sb.kind[0, 0] == PAD)
        (True, True)
        >>> sb.capacity  # grown (in steps of 64) to hold the house's prisms
        128
    """

    box: torch.Tensor  # (B, P, 4) float32: cx, cy, hx, hy
    z: torch.Tensor  # (B, P, 2) float32
    kind: torch.Tensor  # (B, P) int64
    color: torch.Tensor  # (B, P, 3) float32
    texture: torch.Tensor  # (B, P) int64
    texture_scale: torch.Tensor  # (B, P) float32
    semantic: torch.Tensor  # (B, P) int64
    instance: torch.Tensor  # (B, P) int64
    holes: torch.Tensor  # (B, MAX_HOLES, 4) float32 (x0, y0, x1, y1); empty = (1, 1, 0, 0)
    storey_z: torch.Tensor  # (B, MAX_STOREYS, 2) float32 floor and ceiling heights
    building_z: torch.Tensor  # (B, 2) float32 lowest floor, highest ceiling

    @property
    def capacity(self) -> int:
        return int(self.kind.shape[1])

    @classmethod
    def empty(cls, batch: int, capacity: int, device: torch.device) -> SceneBatch:
        """Return a batch of ``batch`` empty slots with room for ``capacity`` prisms."""
        f = dict(dtype=torch.float32, device=device)
        i = dict(dtype=torch.int64, device=device)
        holes = torch.tensor([1.0, 1.0, 0.0, 0.0], **f).expand(batch, MAX_HOLES, 4).clone()
        return cls(
            box=torch.zeros(batch, capacity, 4, **f).index_fill_(2, torch.tensor([2, 3],
                                                                 device=device), 1e-3),
            z=torch.zeros(batch, capacity, 2, **f),
            kind=torch.full((batch, capacity), PAD, **i),
            color=torch.zeros(batch, capacity, 3, **f),
            texture=torch.zeros(batch, capacity, **i),
            texture_scale=torch.ones(batch, capacity, **f),
            semantic=torch.zeros(batch, capacity, **i),
            instance=torch.zeros(batch, capacity, **i),
            holes=holes,
            storey_z=torch.zeros(batch, MAX_STOREYS, 2, **f),
            building_z=torch.zeros(batch, 2, **f),
        )

    def grown(self, capacity: int) -> SceneBatch:
        """Return a copy with at least ``capacity`` prism slots (rounded up to 64)."""
        capacity = -(-capacity // 64) * 64
        if capacity <= self.capacity:
            return self
        out = SceneBatch.empty(self.kind.shape[0], capacity, self.kind.device)
        for f in fields(self):
            old, new = getattr(self, f.name), getattr(out, f.name)
            if old.dim() >= 2 and old.shape[1] == self.capacity and f.name not in (
                    "holes", "storey_z"):
                new[:, : self.capacity] = old
            else:
                new.copy_(old)
        return out

    def write(self, slots: torch.Tensor, houses: list[House]) -> SceneBatch:
        """Return the batch with ``houses`` written into env ``slots`` (grows if needed)."""
        need = max((h.primitives.num for h in houses), default=0)
        out = self.grown(need)
        dev = out.kind.device
        for slot, house in zip(slots.tolist(), houses, strict=True):
            p = house.primitives
            n = p.num
            for name, limit in LABEL_LIMITS.items():
                values = getattr(p, name)
                if n and not 0 <= values.min() <= values.max() < limit:
                    raise ValueError(f"primitives.{name} must be in 0..{limit - 1}; "
                                     f"got {values.min()}..{values.max()}")
            fill = SceneBatch.empty(1, out.capacity, dev)
            fill.box[0, :n] = torch.from_numpy(np.concatenate([p.center, p.half], 1)).float()
            fill.z[0, :n] = torch.from_numpy(p.z).float()
            fill.kind[0, :n] = torch.from_numpy(p.kind)
            fill.color[0, :n] = torch.from_numpy(p.color).float()
            fill.texture[0, :n] = torch.from_numpy(p.texture)
            fill.texture_scale[0, :n] = torch.from_numpy(p.texture_scale).float()
            fill.semantic[0, :n] = torch.from_numpy(p.semantic)
            fill.instance[0, :n] = torch.from_numpy(p.instance)
            for k, hole in enumerate(house.holes[:MAX_HOLES]):
                fill.holes[0, k] = torch.tensor(hole)
            for s, zz in enumerate(house.storeys[:MAX_STOREYS]):
                fill.storey_z[0, s] = torch.tensor(zz)
            fill.building_z[0] = torch.tensor([house.storeys[0][0], house.storeys[-1][1]])
            for f in fields(out):
                getattr(out, f.name)[slot] = getattr(fill, f.name)[0]
        return out

    def to(self, device: torch.device) -> SceneBatch:
        return replace(self, **{f.name: getattr(self, f.name).to(device) for f in fields(self)})
