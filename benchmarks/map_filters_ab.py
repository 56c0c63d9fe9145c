"""Map filters A/B: this checkout's remove_small_blobs and close_holes against a revision's.

    python benchmarks/map_filters_ab.py --base 4eea454                 # m = 480 and 240
    python benchmarks/map_filters_ab.py --base 4eea454 --masks maps.pt  # recorded masks

The base revision's ``torchnav/perception/map_augment.py`` is loaded from git beside this
checkout's. Both filter the same (B, m, m) masks, alternating call by call in one
process, one thread: house-like synthetic ones (walls with doors, specks, an explored
floor with holes, a house box of 40-65 % of the window per env), or with ``--masks`` a
``torch.save``'d ``{"obst": [(B, M, M) bool, ...], "expl": [...]}`` recorded from a run
(its last entry; m = 240 takes the middle of it). One untimed call per tree first (a
numba kernel's compile or cache load). Prints the ms per call of each tree, the median
ratio with its spread over rounds, checks both give the same masks, and writes
``benchmarks/results/map_filters_ab.txt`` (appending).
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).parent / "results" / "map_filters_ab.txt"
MODULE = "torchnav/perception/map_augment.py"


def _load(rev: str, tmp: Path):
    src = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{MODULE}"], check=True,
                         capture_output=True, text=True).stdout
    path = tmp / "base_map_augment.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("base_map_augment", path)
    module = sys.modules[spec.name] = importlib.util.module_from_spec(spec)  # dataclasses
    spec.loader.exec_module(module)
    return module


def house_masks(batch: int, m: int, seed: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
    """Return (obstacle, explored) (B, m, m) masks of synthetic houses."""
    g = torch.Generator().manual_seed(seed)
    obst = torch.zeros(batch, m, m, dtype=torch.bool)
    expl = torch.zeros(batch, m, m, dtype=torch.bool)
    for e in range(batch):
        side = int(m * (0.4 + 0.25 * torch.rand((), generator=g)))
        r0, c0 = (int(v) for v in torch.randint(0, m - side + 1, (2,), generator=g))
        box = (slice(r0, r0 + side), slice(c0, c0 + side))
        expl[e][box] = torch.rand(side, side, generator=g) < 0.97  # holes
        room = side // 4
        expl[e, r0 + room:r0 + 2 * room, c0 + room:c0 + 2 * room] = False  # unseen room
        for k in range(0, side, room):  # walls, 2 cells thick, a door in each
            obst[e, r0 + k:r0 + k + 2, c0:c0 + side] = True
            obst[e, r0:r0 + side, c0 + k:c0 + k + 2] = True
            obst[e, r0 + k:r0 + k + 2, c0 + k + room // 2:c0 + k + room // 2 + 18] = False
        specks = torch.rand(side, side, generator=g) < 0.004
        obst[e][box] |= specks | torch.roll(specks, 1, 1) & (torch.rand(side, side,
                                                                         generator=g) < 0.5)
    return obst, expl


def _ms(f, *args) -> tuple[float, torch.Tensor]:
    t0 = time.perf_counter()
    out = f(*args)
    return (time.perf_counter() - t0) * 1e3, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="git revision to compare against")
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--sizes", type=int, nargs="+", default=[480, 240])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--masks", help="recorded masks (see the module doc)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    from torchnav.perception import map_augment as this
    with tempfile.TemporaryDirectory() as tmp:
        base = _load(args.base, Path(tmp))
    rows = []
    for m in args.sizes:
        if args.masks:
            rec = torch.load(args.masks)
            big = rec["obst"][-1], rec["expl"][-1]
            lo = (big[0].shape[-1] - m) // 2
            obst, expl = (x[:, lo:lo + m, lo:lo + m].contiguous() for x in big)
        else:
            obst, expl = house_masks(args.batch, m)
        for name, mask, arg in (("remove_small_blobs", obst, 6), ("close_holes", expl, 3)):
            times = {"base": [], "this": []}
            for module in (base, this):  # untimed: a numba kernel's compile or cache load
                getattr(module, name)(mask, arg)
            for _ in range(args.rounds):
                outs = {}
                for tree, module in (("base", base), ("this", this)):
                    t, outs[tree] = _ms(getattr(module, name), mask, arg)
                    times[tree].append(t)
                if not torch.equal(outs["base"], outs["this"]):
                    raise SystemExit(f"{name} differs between the trees at m = {m}")
            ratios = [b / t for b, t in zip(times["base"], times["this"], strict=True)]
            rows.append(f"| {name} | {m} | {statistics.median(times['base']):.1f} | "
                        f"{statistics.median(times['this']):.1f} | "
                        f"{statistics.median(ratios):.1f} ({min(ratios):.1f}..{max(ratios):.1f})"
                        f" | {int(mask.sum()) // len(mask)} |")
    lines = [f"# map filters A/B against {args.base} ({time.strftime('%Y-%m-%d %H:%M')}, "
             f"1 thread, B = {mask.shape[0]}, "
             f"{'masks of ' + Path(args.masks).name if args.masks else 'synthetic houses'}; "
             f"{args.rounds} interleaved calls, outputs identical)", "",
             "| filter | m | base ms/call | this ms/call | base / this (spread) | set cells/env |",
             "|---|---|---|---|---|---|", *rows]
    text = "\n".join(lines) + "\n"
    RESULTS.parent.mkdir(exist_ok=True)
    with RESULTS.open("a") as f:
        f.write(text + "\n")
    print(text + f"appended to {RESULTS}")


if __name__ == "__main__":
    main()
