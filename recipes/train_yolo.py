"""Train YOLO11-seg on frames rendered from train houses, through ultralytics' own
training API; evaluate on val-house frames as ``recipes/train_detector.py`` does.

Frames are :func:`train_detector.cached_frames` (random walks, train houses re-skinned
in ``--domain``; held-out frames from the val houses in ``--val-domain``), exported by
:func:`~torchnav.perception.dataset_export.write_yolo_dataset` (class = torchnav
category id, names = torchnav's categories). The net is built from its yaml definition
(``yolo11n-seg.yaml``: nothing pretrained) and trained by ``YOLO.train`` on the CPU with
AMP off, no plots, no dataloader workers, validating only after the last epoch. The run
ends after ``--epochs`` or ``--hours`` (ultralytics' ``time``), whichever is first. Its
last checkpoint is copied to ``--out``, a file the ``yolo`` backend
(:class:`~torchnav.perception.yolo_detector.YoloDetector`) loads, whose class names map
onto torchnav's categories one-to-one; the per-label IoU table of
:func:`train_detector.evaluate` on the val frames is printed and, with ``--table``,
appended to a text file. A rerun with the same ``--out`` resumes an unfinished run.

Ultralytics is kept offline: ``YOLO_OFFLINE`` (no online checks, no telemetry),
``YOLO_AUTOINSTALL=false`` (no pip installs of missing requirements), its settings
file under ``<out>.run/config`` with sync and every logger integration off, and its
dataset check's font download (``check_font``) skipped: plots are off, so no font is used.

    python recipes/train_yolo.py --out outputs/yolo11n_seg_A.pt --epochs 5
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train_detector import (  # noqa: E402
    add_data_arguments,
    cached_frames,
    evaluate,
    report_quality,
)

from torchnav.perception.dataset_export import write_yolo_dataset  # noqa: E402
from torchnav.sim.camera import Camera  # noqa: E402

INTEGRATIONS = ("clearml", "comet", "dvc", "mlflow", "raytune", "tensorboard", "wandb")


def offline_ultralytics(config_dir: Path):
    """Return ``ultralytics.YOLO`` with ultralytics kept from the network (module doc);
    call before anything imports ultralytics in this process, or its settings stay global."""
    config_dir.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("YOLO_CONFIG_DIR", str(config_dir))
    os.environ["YOLO_OFFLINE"] = "1"
    os.environ["YOLO_AUTOINSTALL"] = "false"
    import ultralytics.data.utils
    from ultralytics import YOLO, settings

    settings.update({"sync": False, **dict.fromkeys(INTEGRATIONS, False)})
    ultralytics.data.utils.check_font = lambda *args, **kwargs: None
    return YOLO


def yolo_dataset(cache: Path, frames: dict, val: dict, key: str) -> Path:
    """Return the ``data.yaml`` of ``frames`` / ``val`` exported under ``cache`` (once)."""
    root = cache / f"yolo_{key}"
    data = root / "data.yaml"
    if not data.exists():
        tmp = cache / f"yolo_{key}.{os.getpid()}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        write_yolo_dataset(tmp, {"train": frames, "val": val})
        tmp.replace(root)
    return data


def train(args: argparse.Namespace) -> None:
    torch.set_num_threads(args.threads)
    out = Path(args.out)
    run = Path(f"{out}.run").resolve()
    YOLO = offline_ultralytics(run / "config")
    from torchnav.perception.yolo_detector import YoloDetector

    camera = Camera(args.width, args.height)
    cache = Path(args.cache)
    data = cached_frames(cache, "train", args.domain, args.frames, camera, args.seed)
    val = cached_frames(cache, "val", args.val_domain, args.val_frames, camera, args.seed + 1)
    key = (f"{args.domain}{args.frames}_{args.val_domain}{args.val_frames}_"
           f"{args.width}x{args.height}_s{args.seed}")
    yaml = yolo_dataset(cache, data, val, key)
    last = run / "train" / "weights" / "last.pt"
    t0 = time.time()
    if not out.exists():
        if last.exists():
            print(f"resuming {last}")
            YOLO(str(last)).train(resume=True)
        else:
            YOLO(args.model).train(
                data=str(yaml), epochs=args.epochs, time=args.hours, imgsz=args.imgsz,
                batch=args.batch, device="cpu", workers=0, amp=False, plots=False,
                pretrained=False, val=False, seed=args.seed, project=str(run),
                name="train", exist_ok=True, verbose=False)
        shutil.copyfile(last, out)
        print(f"trained in {time.time() - t0:.0f} s")
    detector = YoloDetector(out, score_threshold=args.score_threshold)
    if detector.label_map.tolist() != list(range(len(detector.names))):
        raise RuntimeError(f"{out}: class names {detector.names} are not torchnav's categories")
    scores = evaluate(detector, val)
    report_quality(out, f"{out.name}: {args.model} trained by ultralytics on domain "
                   f"{args.domain} ({args.frames} frames, {args.epochs} epochs max, "
                   f"{args.hours} h max, imgsz {args.imgsz}), evaluated on "
                   f"{args.val_frames} val frames of domain {args.val_domain} at "
                   f"score {args.score_threshold}", scores, args.table)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_data_arguments(p)
    p.add_argument("--model", default="yolo11n-seg.yaml", help="ultralytics model yaml")
    p.add_argument("--out", default="outputs/yolo11n_seg_A.pt")
    p.add_argument("--imgsz", type=int, default=160, help="ultralytics' square train size")
    p.add_argument("--epochs", type=int, default=5)
    p.add_argument("--hours", type=float, default=None,
                   help="wall-clock budget; ends training before --epochs if reached")
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--score-threshold", type=float, default=0.25)
    train(p.parse_args(argv))


if __name__ == "__main__":
    main()
