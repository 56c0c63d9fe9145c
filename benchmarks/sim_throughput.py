"""Simulator throughput: render frames/s and env steps/s.

    python benchmarks/sim_throughput.py            # table + benchmarks/results/sim_throughput.txt
    python benchmarks/sim_throughput.py --quick    # fewer repetitions

Render: B in {1, 8, 32} at 160x120 and 640x480, eager and ``torch.compile``d, on
random navigable poses in val houses (each env its own house), turning 0.5 rad per
batch: the best and the median of 5 timed rounds (at 160x120 a round is 192 frames or
more, so crowded and empty views both count). Each row also states the cores this job
used and the cores other processes kept busy meanwhile (from /proc/stat): a figure read
beside other work is a lower bound. Env: B = 16 envs stepping random actions with
RenderRGBD (render + collision + bookkeeping), eager and compiled renderer. glibc's
allocator hands big buffers back to the OS after every frame; the script turns that off
with ``mallopt`` (as ``MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=...`` would), which made
compiled env steps 1.4x faster on 2026-12-15 (raw rendering: equal within the machine's
swings); ``--default-malloc`` keeps glibc's default.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import platform
import time
from pathlib import Path

import numpy as np
import torch
from torchrl.envs import TransformedEnv

from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episodes import load_split
from torchnav.sim.render_rgbd import RenderRGBD
from torchnav.sim.renderer import Renderer
from torchnav.sim.scene_batch import SceneBatch
from torchnav.sim.scene_store import SceneStore

RESULTS = Path(__file__).parent / "results" / "sim_throughput.txt"


def _poses(store: SceneStore, scenes: list[str], batch: int, rng):
    poses, zs, houses = [], [], []
    for i in range(batch):
        data = store.scene(scenes[i % len(scenes)])
        g = data.grid
        jj, ii = np.nonzero(g.navigable[0])
        k = int(rng.integers(jj.size))
        poses.append([g.origin[0] + (ii[k] + 0.5) * g.resolution,
                      g.origin[1] + (jj[k] + 0.5) * g.resolution, rng.uniform(-np.pi, np.pi)])
        zs.append(0.88)
        houses.append(data.house)
    return torch.tensor(poses, dtype=torch.float32), torch.tensor(zs), houses


class CoreUse:
    """Cores this process used and cores other processes kept busy over a ``with`` block
    (``own``, ``others``; from process CPU time and /proc/stat, Linux only).

    >>> with CoreUse() as use:
    ...     _ = sum(range(10 ** 6))
    >>> 0.0 < use.own < 3.0 and use.wall > 0
    True
    """

    def __enter__(self) -> CoreUse:
        self._t, self._c, self._busy = time.perf_counter(), time.process_time(), _busy_s()
        return self

    def __exit__(self, *exc) -> None:
        wall = time.perf_counter() - self._t
        self.wall, self.own = wall, (time.process_time() - self._c) / wall
        busy = _busy_s()
        self.others = float("nan") if busy is None or self._busy is None else \
            max(0.0, (busy - self._busy) / wall - self.own)


def _busy_s() -> float | None:
    """CPU seconds the whole machine has spent busy since boot (None without /proc)."""
    try:
        ticks = [int(v) for v in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
    except (OSError, ValueError):
        return None
    idle = ticks[3] + ticks[4]  # idle, iowait
    return (sum(ticks[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def render_fps(store, scenes, batch, width, compiled, reps, rounds: int = 5
               ) -> tuple[float, float, CoreUse]:
    """Best and median frames/s of ``rounds`` timed rounds of ``reps`` batches (after a
    warm-up), and the best round's :class:`CoreUse`."""
    rng = np.random.default_rng(batch * 7 + width)
    pose, cam_z, houses = _poses(store, scenes, batch, rng)
    sb = SceneBatch.empty(batch, 64, torch.device("cpu")).write(torch.arange(batch), houses)
    storey = torch.zeros(batch, dtype=torch.long)
    r = Renderer(Camera(width, width * 3 // 4), compile=compiled)
    for _ in range(12):  # warm-up, two turns: compilation, recompiles as the cull size grows
        pose[:, 2] += 1.1
        r(sb, pose, cam_z, storey)
    timed = []
    for _ in range(rounds):  # load from other jobs only ever slows a round
        with CoreUse() as use:
            for _ in range(reps):
                pose[:, 2] += 0.5
                r(sb, pose, cam_z, storey)
        timed.append((batch * reps / use.wall, use))
    timed.sort(key=lambda t: t[0])
    return timed[-1][0], timed[len(timed) // 2][0], timed[-1][1]


def env_steps(batch, compiled, reps) -> tuple[float, CoreUse]:
    env = TransformedEnv(ObjectNavEnv("val", num_envs=batch), RenderRGBD(compile=compiled))
    td = env.reset()
    gen = torch.Generator().manual_seed(0)
    for _ in range(12):
        td = env.step(td.set("action", torch.randint(1, 4, (batch,), generator=gen)))["next"]
    with CoreUse() as use:
        for _ in range(reps):
            td = env.step(td.set("action", torch.randint(1, 4, (batch,),
                                                         generator=gen)))["next"]
    return batch * reps / use.wall, use


def keep_freed_memory() -> bool:
    """Ask glibc to keep freed buffers (no mmap for big blocks, no trimming)."""
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return False
    m_trim_threshold, m_mmap_max = -1, -4
    return bool(libc.mallopt(m_mmap_max, 0)) and bool(libc.mallopt(m_trim_threshold, 1 << 40))


def _line(row) -> str:
    what, batch, compiled, value, unit, use = row
    return (f"| {what} | {batch} | {'yes' if compiled else 'no'} | {value} | {unit} | "
            f"{use.own:.2f} | {use.others:.2f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--default-malloc", action="store_true")
    args = ap.parse_args()
    malloc = "glibc default" if args.default_malloc or not keep_freed_memory() else \
        "mallopt: no mmap, no trim"
    torch.set_num_threads(min(2, os.cpu_count() or 1))
    # every (batch, resolution) is a new shape: keep them all compiled instead of
    # letting dynamo fall back to eager after its default of 8 recompilations
    torch._dynamo.config.cache_size_limit = 64
    store = SceneStore()
    scenes = sorted(load_split("val").scenes)
    rows = []
    for compiled in (False, True):
        for width in (160, 640):
            for batch in (1, 8, 32):
                reps = max(2, (192 if width == 160 else 6) // batch) if not args.quick else 2
                best, median, cores = render_fps(store, scenes, batch, width, compiled, reps)
                rows.append((f"render {width}x{width * 3 // 4}", batch, compiled,
                             f"{best:.0f} (median {median:.0f})", "frames/s", cores))
                print(_line(rows[-1]), flush=True)
        steps, cores = env_steps(16, compiled, 10 if args.quick else 40)
        rows.append(("env step + RenderRGBD 160x120", 16, compiled, f"{steps:.0f}",
                     "env steps/s", cores))
        print(_line(rows[-1]), flush=True)
    lines = [f"# torchnav simulator throughput ({time.strftime('%Y-%m-%d')}, "
             f"{platform.processor() or platform.machine()}, {torch.get_num_threads()} threads, "
             f"torch {torch.__version__}, CPU, malloc {malloc})", "",
             "| what | B | compiled | throughput | unit | cores: this job | cores: others |",
             "|---|---|---|---|---|---|---|"]
    lines += [_line(row) for row in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(text)
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
