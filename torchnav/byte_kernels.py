"""Exact byte-wise stand-ins for ``torch.where``, ``any`` and ``nonzero`` over uint8/bool maps.

On the CPU (torch 2.14, AVX2, one thread) ``torch.where`` over uint8/bool tensors runs at
4-10 ns per element, about ten times a copy; a bool ``any`` along a row and ``nonzero``
are 20-40x slower than the same scan of a uint8 or int64 view, and a comparison writing
bool from another dtype (``x > 0``, ``a != b``) is 10x slower than ``x.bool()``. The maps
and planner grids are uint8/bool (B, C, M, M), and a partial reset merging them, a
planner choosing per env between two grids or looking for changed cells pays that on
every call. These functions return exactly what the torch calls return, with vectorised
bitwise ops on byte views; other dtypes use the torch call itself. All are batched and
device-agnostic.

>>> import torch
>>> mask = torch.tensor([True, False])
>>> a, b = torch.ones(2, 3, dtype=torch.uint8), torch.zeros(2, 3, dtype=torch.uint8)
>>> rows_where(mask, a, b).tolist()
[[1, 1, 1], [0, 0, 0]]
>>> rows_any(torch.tensor([[False, True], [False, False]])).tolist()
[True, False]
>>> rows_differ(a, torch.tensor([[1, 1, 1], [0, 2, 0]], dtype=torch.uint8)).tolist()
[False, True]
>>> [t.tolist() for t in true_cells(torch.eye(8, dtype=torch.bool)[:3])]
[[0, 1, 2], [0, 1, 2]]
"""

from __future__ import annotations

import torch

BYTE_DTYPES = (torch.uint8, torch.int8, torch.bool)


def _rows_bytes(x: torch.Tensor) -> torch.Tensor:
    return x.reshape(x.shape[0], -1).view(torch.uint8)


def rows_where(mask: torch.Tensor, a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Return ``torch.where(mask[:, None, ...], a, b)`` for a (B,) bool ``mask`` and ``a``,
    ``b`` of one shape (B, ...): env ``i``'s row from ``a`` where ``mask[i]``, else from ``b``.

    Byte tensors of one dtype take a bitwise select (``b ^ ((a ^ b) & keep)``).
    """
    if a.dtype not in BYTE_DTYPES or a.dtype != b.dtype or a.shape != b.shape or a.dim() < 2:
        return torch.where(mask.view(-1, *(1,) * (a.dim() - 1)), a, b)
    keep = mask.to(torch.uint8).neg_().view(-1, 1)  # 0xFF where a's row is taken
    bb = _rows_bytes(b)
    out = torch.bitwise_xor(_rows_bytes(a), bb)
    out &= keep
    out ^= bb
    return out.view(a.dtype).view(a.shape)


def rows_any(x: torch.Tensor) -> torch.Tensor:
    """Return ``x.flatten(1).any(1)`` for a bool or byte ``x`` (B, ...): whether each row
    holds a nonzero."""
    return _rows_bytes(x).amax(1) > 0


def rows_differ(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Return ``(a != b).flatten(1).any(1)`` for ``a``, ``b`` of one shape (B, ...): whether
    each env's rows differ anywhere (byte tensors: an xor, no bool comparison)."""
    if a.dtype not in BYTE_DTYPES or a.dtype != b.dtype or a.shape != b.shape:
        return (a != b).flatten(1).any(1)
    return rows_any(torch.bitwise_xor(_rows_bytes(a), _rows_bytes(b)))


def true_cells(x: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Return ``x.nonzero(as_tuple=True)`` for a bool ``x``, in the same (row-major) order.

    The scan runs over 8-byte words first and looks inside the nonzero ones only, so a
    sparse ``x`` costs one pass over ``x.numel() / 8`` words.
    """
    flat = x.reshape(-1)
    if flat.numel() % 8 or x.dim() == 0 or flat.storage_offset() % 8:
        return x.nonzero(as_tuple=True)
    word = flat.view(torch.int64).nonzero()[:, 0]
    inner, byte = flat.view(torch.uint8).view(-1, 8)[word].nonzero(as_tuple=True)
    return torch.unravel_index(word[inner] * 8 + byte, x.shape)
