"""``StatefulTransform``: a transform whose per-env state is registered buffers it owns.

TorchRL's ``Transform.clone()`` copies the module but shares its buffer tensors, so a
clone stepping in another env would write into the original's state; and state kept
in plain attributes or dicts is missing from ``state_dict()``. A subclass registers
its per-env state with ``register_buffer(name, None)`` in ``__init__`` (allocated on
the first reset, once the batch size is known) and then:

- ``clone()`` gives the copy its own tensors (a copy of the current state);
- ``state_dict()`` holds every allocated buffer, and ``load_state_dict()`` into a
  fresh transform allocates the buffers it has not sized yet, so a chain's state can
  be saved mid-episode and restored;
- ``.to(device)`` moves the state with the module.

Non-tensor state goes through ``get_extra_state`` / ``set_extra_state``.
"""

from __future__ import annotations

from typing import Self

import torch
from torchrl.envs.transforms import Transform


class StatefulTransform(Transform):
    """A Transform whose registered buffers are per-env state: cloned, saved, restored.

    Examples:
        >>> import torch
        >>> class Counter(StatefulTransform):
        ...     def __init__(self):
        ...         super().__init__()
        ...         self.register_buffer("count", None)
        >>> a = Counter()
        >>> a.count = torch.zeros(2)
        >>> b = a.clone()
        >>> b.count += 1
        >>> a.count.tolist(), b.count.tolist()  # the clone owns its state
        ([0.0, 0.0], [1.0, 1.0])
        >>> c = Counter()
        >>> _ = c.load_state_dict(b.state_dict())  # sized from the saved state
        >>> c.count.tolist()
        [1.0, 1.0]
    """

    def clone(self) -> Self:
        twin = super().clone()
        for name, buf in self._buffers.items():
            twin._buffers[name] = None if buf is None else buf.clone()
        return twin

    def _load_from_state_dict(self, state_dict, prefix, local_metadata, strict, missing_keys,
                              unexpected_keys, error_msgs) -> None:
        for name, buf in self._buffers.items():
            saved = state_dict.get(prefix + name)
            if saved is not None and (buf is None or buf.shape != saved.shape):
                device = buf.device if buf is not None else saved.device
                self._buffers[name] = torch.empty_like(saved, device=device)
        super()._load_from_state_dict(state_dict, prefix, local_metadata, strict, missing_keys,
                                      unexpected_keys, error_msgs)
