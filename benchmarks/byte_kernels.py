"""The byte kernels against the torch calls they stand in for, on the map shapes.

    python benchmarks/byte_kernels.py                # B = 16, M = 240 and 480, 1 thread

Times ``torch.where`` with a per-env mask against ``rows_where`` (a partial reset's merge
of the (B, C, M, M) uint8 local map; the planner's (B, M, M) bool goal choice), the
compressed map's codes by one masked fill per layer against ``map_codes``, a bool
row ``any`` against ``rows_any`` and ``nonzero`` against ``true_cells`` (a few changed
cells of a (B, M, M) grid), interleaved call by call, checks each pair returns equal
tensors, and writes ``benchmarks/results/byte_kernels.txt``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).parent))
from ab_trees import append_table  # noqa: E402
from interleaved_calls import median_ms  # noqa: E402

from torchnav.byte_kernels import rows_any, rows_where, true_cells  # noqa: E402
from torchnav.perception.map_rgb import LAYERS, map_codes  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "byte_kernels.txt"


def cases(b: int, m: int) -> dict:
    """Return name -> (torch call, byte kernel) on inputs of the maps' shapes."""
    g = torch.Generator().manual_seed(0)
    local = torch.randint(0, 2, (b, 20, m, m), generator=g, dtype=torch.uint8)
    fresh = torch.zeros_like(local)
    reset = torch.zeros(b, dtype=torch.bool)
    reset[3] = True
    grid = torch.rand(b, m, m, generator=g) > 0.5
    point = torch.zeros_like(grid)
    found = ~reset
    changed = torch.rand(b, m, m, generator=g) > 0.9995
    return {
        f"map codes (B, 20, {m}, {m})": (
            lambda: masked_fill_codes(local), lambda: map_codes(local)),
        f"merge uint8 (B, 20, {m}, {m})": (
            lambda: torch.where(~reset[:, None, None, None], local, fresh),
            lambda: rows_where(~reset, local, fresh)),
        f"choose bool (B, {m}, {m})": (
            lambda: torch.where(found[:, None, None], grid, point),
            lambda: rows_where(found, grid, point)),
        f"any per env (B, {m}, {m})": (
            lambda: changed.flatten(1).any(1), lambda: rows_any(changed)),
        f"nonzero (B, {m}, {m}), 0.05 % set": (
            lambda: changed.nonzero(as_tuple=True), lambda: true_cells(changed)),
    }


def masked_fill_codes(local: torch.Tensor) -> torch.Tensor:
    """The compressed map's codes by one masked fill per layer (map_codes before 2026-12-24)."""
    code = torch.zeros((local.shape[0], *local.shape[2:]), dtype=torch.uint8)
    for ch, value in LAYERS:
        code.masked_fill_(local[:, ch] > 0, value)
    return code.long()


def same(a, b) -> bool:
    if isinstance(a, tuple):
        return all(torch.equal(x, y) for x, y in zip(a, b, strict=True))
    return torch.equal(a, b)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--sizes", type=int, nargs="+", default=[240, 480])
    ap.add_argument("--calls", type=int, default=30)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    lines = [f"# byte kernels against torch ({time.strftime('%Y-%m-%d %H:%M')}, "
             f"{os.uname().machine}, {args.threads} thread(s), torch {torch.__version__}, "
             f"B = {args.batch}; median ms of {args.calls} interleaved calls)", "",
             "| operation | torch ms | byte kernel ms | speed-up | equal |",
             "|---|---|---|---|---|"]
    for m in args.sizes:
        for name, (ref, ours) in cases(args.batch, m).items():
            ms = median_ms({"ref": ref, "ours": ours}, args.calls)
            r, o = ms["ref"], ms["ours"]
            equal = same(ref(), ours())
            lines.append(f"| {name} | {r:.2f} | {o:.2f} | {r / o:.1f}x | {equal} |")
    print(append_table(RESULTS, lines))


if __name__ == "__main__":
    main()
