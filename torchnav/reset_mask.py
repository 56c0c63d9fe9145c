"""Which envs a transform's ``_reset`` is resetting (all of them on a full reset).

>>> import torch
>>> from tensordict import TensorDict
>>> out = TensorDict({}, [3])
>>> reset_mask(None, out).tolist()
[True, True, True]
>>> reset_mask(TensorDict({"_reset": torch.tensor([[True], [False], [True]])}, [3]), out).tolist()
[True, False, True]
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase


def reset_mask(tensordict: TensorDictBase | None, tensordict_reset: TensorDictBase
               ) -> torch.Tensor:
    """Return the (B,) bool mask of the envs being reset."""
    b = tensordict_reset.batch_size[0]
    if tensordict is not None and "_reset" in tensordict:
        return tensordict["_reset"].reshape(b)
    return torch.ones(b, dtype=torch.bool, device=tensordict_reset.device)
