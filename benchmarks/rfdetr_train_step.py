"""Cost of training RF-DETR-Seg in-domain on this CPU: one short epoch of RF-DETR's own
training API (``RFDETRSeg*.train``, PyTorch Lightning) on a few dozen domain-A
train-house frames exported as Roboflow COCO, timing each training step.

The frames are ``recipes/train_detector.py``'s cached ones (those with at least one
instance), exported by :func:`~torchnav.perception.dataset_export.write_coco_dataset`;
the net starts untrained (``pretrain_weights=None``: nothing is downloaded) and trains
at the fixed ``--resolution`` (multi-scale off). A step's
time is the wall time between consecutive calls of the Lightning module's
``training_step`` (forward, loss, backward, optimiser step, next batch). Needs
``rfdetr[train]``.

    python benchmarks/rfdetr_train_step.py --frames 32 --batch 2 --resolution 312
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "recipes"))
from train_detector import cached_frames  # noqa: E402

from torchnav.perception.dataset_export import frame_instances, write_coco_dataset  # noqa: E402
from torchnav.perception.rfdetr_detector import MODEL_SIZES  # noqa: E402
from torchnav.sim.camera import Camera  # noqa: E402


def with_instances(frames: dict, n: int) -> dict:
    """Return the first ``n`` of ``frames`` that hold at least one instance."""
    keep = [i for i, inst in enumerate(frame_instances(frames)) if inst][:n]
    return {k: v[keep] for k, v in frames.items()}


def step_times(model, dataset: Path, out: Path, args: argparse.Namespace) -> list[float]:
    """Run one epoch of ``model.train``; return the seconds between training steps."""
    from rfdetr.training.module_model import RFDETRModelModule

    stamps: list[float] = []
    step = RFDETRModelModule.training_step

    def timed(self, *a, **k):
        stamps.append(time.perf_counter())
        return step(self, *a, **k)

    RFDETRModelModule.training_step = timed
    try:
        model.train(dataset_dir=str(dataset), output_dir=str(out), epochs=1,
                    batch_size=args.batch, grad_accum_steps=1, num_workers=0, device="cpu",
                    resolution=args.resolution, tensorboard=False, use_ema=False,
                    run_test=False, progress_bar=None, checkpoint_interval=1,
                    eval_backend="faster_coco_eval", multi_scale=False)
    finally:
        RFDETRModelModule.training_step = step
    return [b - a for a, b in zip(stamps, stamps[1:], strict=False)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--size", default="nano", choices=list(MODEL_SIZES))
    p.add_argument("--frames", type=int, default=32)
    p.add_argument("--batch", type=int, default=2)
    p.add_argument("--resolution", type=int, default=312, help="RF-DETR's square input")
    p.add_argument("--cache", default="outputs/detector_frames")
    p.add_argument("--threads", type=int, default=1)
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    import rfdetr

    camera, cache = Camera(160, 120), Path(args.cache)
    train = with_instances(cached_frames(cache, "train", "A", 1600, camera, 0), args.frames)
    val = with_instances(cached_frames(cache, "val", "A", 320, camera, 1), 8)
    with tempfile.TemporaryDirectory() as tmp:
        dataset = write_coco_dataset(Path(tmp) / "coco", {"train": train, "valid": val,
                                                           "test": val})
        model = getattr(rfdetr, MODEL_SIZES[args.size])(pretrain_weights=None, device="cpu")
        t0 = time.perf_counter()
        times = step_times(model, dataset, Path(tmp) / "run", args)
        epoch = time.perf_counter() - t0
    steps_1600 = 1600 / args.batch * statistics.median(times)
    print(f"RF-DETR-Seg {args.size} at {args.resolution}px, batch {args.batch}, "
          f"{args.threads} thread(s), {len(train['rgb'])} frames: epoch (with setup and "
          f"validation on 8 frames) {epoch:.0f} s; {len(times)} timed steps: median "
          f"{statistics.median(times):.2f} s, max {max(times):.2f} s; an epoch of 1600 "
          f"frames at that median: {steps_1600 / 60:.0f} min")


if __name__ == "__main__":
    main()
