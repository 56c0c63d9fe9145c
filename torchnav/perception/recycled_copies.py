"""``RecycledCopies``: per-step copies of a state tensor in memory reused once nobody holds it.

A transform that hands out a copy of its state every step (the map window, the pooled
map) allocates a new tensor each time. Above glibc's mmap threshold (32 MB at most)
each such tensor is a fresh mapping whose pages fault in on the first write, and on
the CPU that costs several times the copy itself: at B = 16, M = 480 the 74 MB
``local_map`` took 70-95 ms to clone and 12 ms to copy into memory already mapped.
``RecycledCopies`` keeps the last few tensors it handed out and copies into one again
only when no one else holds it: no other Python reference to the tensor and no other
user of its storage (a view, a tensordict entry, a NumPy array), so a copy a caller
still holds is never overwritten. The values are those of a ``clone``.
"""

from __future__ import annotations

import sys

import torch


def _storage_users(t: torch.Tensor) -> int:
    return torch._C._storage_Use_Count(t.untyped_storage()._cdata)


class RecycledCopies:
    """Hand out contiguous copies of tensors, reusing a copy's memory once it is free.

    Args:
        keep: how many handed-out copies to track (the oldest is let go beyond that).

    Examples:
        >>> import torch
        >>> copies = RecycledCopies()
        >>> a = copies.copy(torch.zeros(3))
        >>> b = copies.copy(torch.ones(3))  # ``a`` is still held: a new tensor
        >>> a.tolist(), b.tolist()
        ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
        >>> ptr = b.data_ptr(); del a, b
        >>> copies.copy(torch.full((3,), 2.0)).data_ptr() == ptr  # both free: reused
        True
    """

    def __init__(self, keep: int = 4):
        self.keep = keep
        self._copies: list[tuple[torch.Tensor, int]] = []  # (tensor, its storage users alone)

    def copy(self, src: torch.Tensor) -> torch.Tensor:
        """Return a contiguous tensor equal to ``src``, in a free earlier copy if one fits."""
        for t, alone in self._copies:
            # references: the list's tuple, the loop's ``t`` and getrefcount's argument
            if t.shape == src.shape and t.dtype == src.dtype and t.device == src.device \
                    and sys.getrefcount(t) == 3 and _storage_users(t) == alone:
                return t.copy_(src)
        out = src.clone(memory_format=torch.contiguous_format)
        self._copies = [(out, _storage_users(out))] + self._copies[:self.keep - 1]
        return out
