"""Binary disk dilation of batched grids by separable sliding maxima (no convolution).

A disk of radius r cells is the union of rectangles (2a + 1) x (2 w(a) + 1) with
w(a) = floor(sqrt(r^2 + r - a^2)); each rectangle is two 1-D sliding maxima, each
computed in O(log w) shifted maxima (torch's max_pool2d with 1-D kernels is several
times slower on CPU), and
``rectangles`` of them (evenly spread over a) approximate the disk from inside
(all of them: exact). For r <= 3 three rectangles are exact.

>>> import torch
>>> m = torch.zeros(1, 9, 9, dtype=torch.bool); m[0, 4, 4] = True
>>> disk_dilation(m, 3)[0].sum().item()  # the 37-cell disk of radius 3
37
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F


def _half_widths(radius: int) -> list[tuple[int, int]]:
    return [(a, math.isqrt(radius * radius + radius - a * a)) for a in range(radius + 1)]


def _sliding_max(x: torch.Tensor, half: int, dim: int) -> torch.Tensor:
    """Return the max of x over [i - half, i + half] along ``dim`` (zeros outside)."""
    if half == 0:
        return x
    n, length = x.shape[dim], 2 * half + 1
    pad = [0, 0] * (x.dim() - 1 - dim % x.dim()) + [half, half]
    y = F.pad(x, pad)
    span = 1
    while 2 * span <= length:  # y[i] = max over [i, i + 2 span)
        y = torch.maximum(y.narrow(dim, 0, y.shape[dim] - span), y.narrow(dim, span,
                                                                        y.shape[dim] - span))
        span *= 2
    rest = length - span
    if rest:
        y = torch.maximum(y.narrow(dim, 0, y.shape[dim] - rest), y.narrow(dim, rest,
                                                                        y.shape[dim] - rest))
    return y.narrow(dim, 0, n)


def disk_dilation(mask: torch.Tensor, radius: int, rectangles: int = 4) -> torch.Tensor:
    """Return (B, M, N) bool ``mask`` (bool, or uint8 whose nonzero cells are set: a map
    channel needs no conversion) dilated by a disk of ``radius`` cells (0: a copy)."""
    if radius <= 0:
        return mask.to(torch.bool, copy=True)  # .bool(): 10x faster than != 0 on the CPU
    steps = _half_widths(radius)
    pick = sorted({round(i * radius / max(1, rectangles - 1)) for i in range(rectangles)})
    # a rectangle inside a taller one of the same width adds nothing
    pick = [a for i, a in enumerate(pick) if all(steps[b][1] < steps[a][1] for b in pick[i + 1:])]
    rows, done = mask.to(torch.uint8), 0
    out = None
    for a in pick:  # sliding maxima compose: half a = half done, then half a - done
        rows, done = _sliding_max(rows, a - done, 1), a
        wide = _sliding_max(rows, steps[a][1], 2)
        out = wide if out is None else torch.maximum(out, wide)
    return out.bool()
