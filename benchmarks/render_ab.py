"""Renderer A/B: this checkout's renderer against the one at a git revision, interleaved.

    python benchmarks/render_ab.py --base 4c4939b            # B = 32 and 8 at 160x120
    python benchmarks/render_ab.py --base HEAD~1 --batch 32 --width 640

Both renderers are compiled and run on the same random navigable poses in val houses,
alternating rounds in one process, so load on the machine hits both alike (a full
``sim_throughput.py`` table is only comparable across quiet runs). The outputs of the
warm-up frames must be bit-identical. Prints a table and writes
``benchmarks/results/render_ab.txt``.
"""

from __future__ import annotations

import argparse
import importlib.util
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from torchnav.sim import renderer as current
from torchnav.sim.camera import Camera
from torchnav.sim.episodes import load_split
from torchnav.sim.scene_batch import SceneBatch
from torchnav.sim.scene_store import SceneStore

sys.path.insert(0, str(Path(__file__).parent))
from sim_throughput import _poses, keep_freed_memory  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "render_ab.txt"


def renderer_at(rev: str):
    """Return the ``torchnav.sim.renderer`` module as it was at git revision ``rev``."""
    src = subprocess.run(["git", "show", f"{rev}:torchnav/sim/renderer.py"], check=True,
                         capture_output=True, text=True, cwd=Path(__file__).parent).stdout
    path = Path(tempfile.mkdtemp()) / "renderer_base.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("renderer_base", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["renderer_base"] = mod
    spec.loader.exec_module(mod)
    return mod


def ab_fps(base, store, scenes, batch: int, width: int, rounds: int,
           settings: current.RenderSettings) -> tuple[list, list, list]:
    """Return frames/s per round of the base and the current renderer, and the seconds
    each spent in its 12 warm-up frames (compilation)."""
    pose, cam_z, houses = _poses(store, scenes, batch, np.random.default_rng(1))
    sb = SceneBatch.empty(batch, 64, torch.device("cpu")).write(torch.arange(batch), houses)
    storey = torch.zeros(batch, dtype=torch.long)
    cam = Camera(width, width * 3 // 4)
    pair = (base.Renderer(cam, compile=True), current.Renderer(cam, settings, compile=True))
    warm = [0.0, 0.0]
    for _ in range(12):
        pose[:, 2] += 1.1
        a, b = (_timed(r, warm, i, sb, pose, cam_z, storey) for i, r in enumerate(pair))
        bad = [k for k in a if not torch.equal(a[k], b[k])]
        if bad:
            raise AssertionError(f"outputs differ from the base renderer: {bad}")
    reps = max(3, 96 // batch)
    fps: tuple[list, list] = ([], [])
    for _ in range(rounds):
        for r, out in zip(pair, fps, strict=True):
            t0 = time.perf_counter()
            for _ in range(reps):
                pose[:, 2] += 0.5
                r(sb, pose, cam_z, storey)
            out.append(batch * reps / (time.perf_counter() - t0))
    return (*fps, warm)


def _timed(fn, spent: list, i: int, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    spent[i] += time.perf_counter() - t0
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="git revision to compare against")
    ap.add_argument("--batch", type=int, nargs="+", default=[32, 8])
    ap.add_argument("--width", type=int, default=160)
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--band-prisms", type=int, default=current.RenderSettings.band_prisms,
                    help="the current renderer's RenderSettings.band_prisms")
    args = ap.parse_args()
    settings = current.RenderSettings(band_prisms=args.band_prisms)
    keep_freed_memory()
    torch.set_num_threads(2)
    torch._dynamo.config.cache_size_limit = 64
    base = renderer_at(args.base)
    store, scenes = SceneStore(), sorted(load_split("val").scenes)
    lines = [f"# renderer A/B vs {args.base} ({time.strftime('%Y-%m-%d')}, "
             f"{platform.machine()}, 2 threads, torch {torch.__version__}, CPU, compiled, "
             f"{args.width}x{args.width * 3 // 4}, {args.rounds} interleaved rounds; "
             f"current: {settings}; outputs bit-identical)", "",
             "| B | base frames/s (best) | current frames/s (best) | ratio of bests | "
             "median ratio per round (spread) | warm-up s (base, current) |",
             "|---|---|---|---|---|---|"]
    for batch in args.batch:
        old, new, warm = ab_fps(base, store, scenes, batch, args.width, args.rounds, settings)
        ratios = np.divide(new, old)
        lines.append(f"| {batch} | {max(old):.0f} | {max(new):.0f} | "
                     f"{max(new) / max(old):.2f} | {float(np.median(ratios)):.2f} "
                     f"({ratios.min():.2f}..{ratios.max():.2f}) | "
                     f"{warm[0]:.0f}, {warm[1]:.0f} |")
        print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(text)
    print(text + f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
