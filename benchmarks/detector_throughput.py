"""Detector throughput: frames per second of each available Detect backend.

    python benchmarks/detector_throughput.py   # table + results/detector_throughput.txt

Frames are rendered once per resolution (160x120 and 640x480) from 8 envs in val
houses; the timed loop calls the backend (no grad) on a batch of B frames and repeats
until ``--seconds`` have passed (at least once). ``learned`` and ``maskrcnn`` are
untrained networks of the real architectures (speed does not depend on the weights);
Mask R-CNN runs at the frame's own size (``min_size`` = H, ``max_size`` = W), B = 1.
``yolo`` (listed when ultralytics is installed) is an untrained YOLO11n-seg built from
its yaml at score threshold 0, so all 100 detections per frame are painted (the worst
case); ``rfdetr`` (listed when rfdetr is installed) is an untrained RF-DETR-Seg Nano at
score threshold 0 (its 100 queries painted), resized by RF-DETR to its 312 x 312 input
whatever the frame size. One torch thread; the load average is printed, since the
machine is shared.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import tempfile
import time
from pathlib import Path

import torch
from torchrl.envs import TransformedEnv
from torchvision.models.detection import maskrcnn_resnet50_fpn

from torchnav import keys
from torchnav.perception.detect import make_detector
from torchnav.perception.learned_detector import build_network, make_manifest, save_checkpoint
from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD

RESULTS = Path(__file__).parent / "results" / "detector_throughput.txt"
SIZES = ((160, 120), (640, 480))


def frames(width: int, height: int, batch: int = 8):
    env = TransformedEnv(ObjectNavEnv("val", num_envs=batch), RenderRGBD(Camera(width, height)))
    td = env.reset()
    return env.step(td.set(keys.ACTION, torch.ones(batch, dtype=torch.long)))["next"]


def rate(detector, td, batch: int, seconds: float) -> float:
    inputs = [td.get(k)[:batch] for k in detector.in_keys]
    with torch.no_grad():
        detector(*inputs)  # warm-up
        n, t0 = 0, time.perf_counter()
        while n == 0 or time.perf_counter() - t0 < seconds:
            detector(*inputs)
            n += 1
    return n * batch / (time.perf_counter() - t0)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seconds", type=float, default=2.0)
    args = p.parse_args()
    torch.set_num_threads(1)
    tmp = Path(tempfile.mkdtemp())
    arch = "lraspp_mobilenet_v3_large"
    rows = [f"{'backend':<10}{'size':>9}{'B':>4}{'frames/s':>11}"]
    for w, h in SIZES:
        td = frames(w, h)
        save_checkpoint(tmp / "learned.pt", build_network(arch), make_manifest(arch, (h, w), "A"))
        torch.save(maskrcnn_resnet50_fpn(weights=None, weights_backbone=None).state_dict(),
                   tmp / "maskrcnn.pt")
        backends = {"gt": ({}, 8), "noisy": ({}, 8),
                    "learned": ({"checkpoint": tmp / "learned.pt"}, 8),
                    "maskrcnn": ({"checkpoint": tmp / "maskrcnn.pt", "min_size": h,
                                  "max_size": w}, 1)}
        if importlib.util.find_spec("ultralytics") is not None:  # untrained YOLO11n-seg
            backends["yolo"] = ({"checkpoint": "yolo11n-seg.yaml", "score_threshold": 0.0}, 8)
        if importlib.util.find_spec("rfdetr") is not None:  # untrained RF-DETR-Seg Nano
            backends["rfdetr"] = ({"untrained": True, "score_threshold": 0.0}, 8)
        for name, (options, batch) in backends.items():
            fps = rate(make_detector(name, **options), td, batch, args.seconds)
            rows.append(f"{name:<10}{f'{w}x{h}':>9}{batch:>4}{fps:>11.1f}")
            print(rows[-1], flush=True)
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    text = (f"Detector throughput, torch {torch.__version__}, 1 thread, {platform.machine()}, "
            f"{os.cpu_count()} cores, load average {load}\n" + "\n".join(rows) + "\n")
    print(text)
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(text)


if __name__ == "__main__":
    main()
