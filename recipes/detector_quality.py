"""Measure a detector checkpoint's quality on held-out val-house frames.

Runs the ``Detect`` backend ``--backend`` (``learned``, ``yolo``, ``maskrcnn``) from
``--checkpoint`` on rendered val frames (cached as ``recipes/train_detector.py`` caches
them), prints the per-label IoU table, appends it to ``--table`` if given, and writes it
beside the checkpoint (``<checkpoint>.quality.json``), where the study shows it beside
the detector's rows. The training recipes do this themselves; this one is for a
checkpoint trained elsewhere (a COCO Mask R-CNN, say) or before the quality file existed.

    python recipes/detector_quality.py --checkpoint outputs/detector_A.pt --val-frames 480
    python recipes/detector_quality.py --checkpoint outputs/yolo11n_seg_A.pt --backend yolo
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train_detector import add_data_arguments, cached_frames, evaluate, report_quality  # noqa: E402

from torchnav.perception.detect import make_detector  # noqa: E402
from torchnav.sim.camera import Camera  # noqa: E402

BACKENDS = ("learned", "yolo", "maskrcnn")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_data_arguments(p)
    p.add_argument("--checkpoint", required=True)
    p.add_argument("--backend", default="learned", choices=BACKENDS)
    p.add_argument("--options", default="{}",
                   help='the backend\'s other options as JSON, e.g. \'{"score_threshold": 0.5}\'')
    args = p.parse_args(argv)
    ckpt = Path(args.checkpoint)
    if not ckpt.is_file():
        raise SystemExit(f"--checkpoint={ckpt}: no such file")
    torch.set_num_threads(args.threads)
    options = json.loads(args.options)
    detector = make_detector(args.backend, checkpoint=ckpt, **options)
    val = cached_frames(Path(args.cache), "val", args.val_domain, args.val_frames,
                        Camera(args.width, args.height), args.seed + 1)
    extra = "".join(f", {k}={v}" for k, v in options.items())
    domain = getattr(detector, "manifest", {}).get("appearance_domain")
    trained = f", trained on domain {domain}" if domain else ""
    report_quality(ckpt, f"{ckpt.name}: the {args.backend} backend{trained}{extra}, evaluated on "
                   f"{args.val_frames} val frames of domain {args.val_domain}",
                   evaluate(detector, val), args.table)


if __name__ == "__main__":
    main()
