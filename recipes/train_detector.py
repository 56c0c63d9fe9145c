"""Train a detector on frames rendered from train houses; evaluate on val.

``--architecture`` picks the network: a torchvision segmentation model for the
``learned`` backend (LR-ASPP MobileNetV3 by default; per-pixel class-weighted
cross-entropy), or ``maskrcnn_resnet50_fpn`` for the ``maskrcnn`` backend (Mask R-CNN's
own losses on instance targets from the rendered ground truth). ``--init`` starts from
a weights file, for instance a COCO Mask R-CNN checkpoint: every tensor whose shape
matches is loaded, so only the class-specific heads start fresh (fine-tuning).

Frames come from random walks of :class:`~torchnav.sim.env.ObjectNavEnv` in the
``train`` split's houses, re-skinned in the chosen appearance domain (a scene id's last
field: ``tn2-s000001-f1-B`` is train house 1 in domain B). Held-out frames come from
the ``val`` houses (other seeds) in ``--val-domain`` (A, the benchmark's look). Rendered
frames are cached under ``--cache``. The checkpoint is written atomically every
``--ckpt-every`` steps with the optimiser state to ``<out>.progress``, and a rerun with
the same ``--out`` resumes from it; ``--out`` itself is written once training and the
val evaluation end, without the optimiser state, so a run that uses it never reads a
half-trained net (a rerun with more ``--steps`` continues from its weights). The final
checkpoint's manifest holds the val mIoU; the per-category table is printed, written
beside the checkpoint (``<out>.quality.json``, which the study shows beside the
detector's rows) and, with ``--table``, appended to a text file.

    python recipes/train_detector.py --domain B --out outputs/detector_B.pt --steps 300
    python recipes/train_detector.py --architecture maskrcnn_resnet50_fpn \
        --init coco_maskrcnn.pt --out outputs/maskrcnn_A.pt --lr 1e-4 --steps 300
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import torch
import torch.nn.functional as F
from tqdm import tqdm

from torchnav.perception.detector import Detector
from torchnav.perception.detector_frames import cached_frames
from torchnav.perception.detector_quality import write_quality
from torchnav.perception.instance_targets import instance_targets
from torchnav.perception.learned_detector import (
    ARCHITECTURES,
    LABELS,
    LearnedDetector,
    build_network,
    make_manifest,
    normalise,
    save_checkpoint,
)
from torchnav.perception.maskrcnn_detector import ARCHITECTURE as MASKRCNN
from torchnav.perception.maskrcnn_detector import (
    FINETUNED_LABELS,
    MaskRCNNDetector,
    build_maskrcnn,
)
from torchnav.perception.seg_metrics import confusion_matrix, segmentation_scores
from torchnav.sim.camera import Camera

Loss = Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor]  # rgb, sem, inst


def class_weights(semantic: torch.Tensor) -> torch.Tensor:
    """Return inverse-square-root-frequency loss weights (mean 1, unseen labels 1)."""
    freq = torch.bincount(semantic.reshape(-1).long(), minlength=len(LABELS)).double()
    w = torch.where(freq > 0, (freq.sum() / freq.clamp_min(1)).sqrt(), 0.0)
    w = w / w[freq > 0].mean()
    return torch.where(freq > 0, w, 1.0).clamp(max=20.0).float()


def evaluate(detector: LearnedDetector, frames: dict, batch: int = 32) -> dict:
    """Return :func:`segmentation_scores` of ``detector`` on ``frames``."""
    conf = 0
    with torch.no_grad():
        for i in range(0, len(frames["rgb"]), batch):
            pred = detector(frames["rgb"][i:i + batch])
            conf = conf + confusion_matrix(pred, frames["semantic"][i:i + batch])
    return segmentation_scores(conf)


def format_table(title: str, scores: dict) -> str:
    rows = [title, f"{'label':<14}{'IoU':>7}{'prec':>7}{'recall':>7}{'gt px':>10}"]
    for i, name in enumerate(LABELS):
        vals = [f"{float(scores[k][i]):7.3f}" for k in ("iou", "precision", "recall")]
        rows.append(f"{name:<14}{''.join(vals)}{int(scores['support'][i]):>10}")
    rows.append(f"mIoU (15 categories + other, present in val): {float(scores['miou']):.3f}")
    return "\n".join(rows) + "\n"


def report_quality(checkpoint: Path, title: str, scores: dict, path: str | None) -> None:
    """Print the quality table of ``checkpoint``, append it to ``path`` (if given) and
    write it beside the checkpoint (:func:`~torchnav.perception.detector_quality.
    write_quality`), where the study reads it."""
    table = format_table(title, scores)
    print(table)
    if path:
        with open(path, "a") as f:
            f.write(table + "\n")
    write_quality(checkpoint, title, scores)


def load_matching(net: torch.nn.Module, path: str) -> None:
    """Load the tensors of checkpoint ``path`` whose names and shapes match ``net``'s."""
    ckpt = torch.load(path, map_location="cpu", weights_only=True)
    state, own = ckpt.get("model", ckpt), net.state_dict()
    keep = {k: v for k, v in state.items() if k in own and own[k].shape == v.shape}
    if not keep:
        raise ValueError(f"init={path!r}: no tensor matches the network's names and shapes")
    net.load_state_dict(keep, strict=False)
    print(f"init: {len(keep)} of {len(own)} tensors from {path}")


def segmentation_trainee(args: argparse.Namespace, data: dict) -> tuple[torch.nn.Module, Loss]:
    """Return a segmentation network and its loss: class-weighted per-pixel cross-entropy."""
    net = build_network(args.architecture)
    weights = class_weights(data["semantic"])

    def loss(rgb: torch.Tensor, sem: torch.Tensor, inst: torch.Tensor) -> torch.Tensor:
        return F.cross_entropy(net(normalise(rgb))["out"], sem.long(), weight=weights)
    return net, loss


def maskrcnn_trainee(args: argparse.Namespace, data: dict) -> tuple[torch.nn.Module, Loss]:
    """Return Mask R-CNN and its loss: the sum of its box, class, mask and RPN losses.

    Fine-tuning (``--init``) freezes the stem, the first two ResNet stages and all batch
    norms, as torchvision does for a pretrained model; from scratch everything trains.
    """
    net = build_maskrcnn(min_size=args.height, max_size=args.width,
                         trainable_layers=3 if args.init else 5)

    def loss(rgb: torch.Tensor, sem: torch.Tensor, inst: torch.Tensor) -> torch.Tensor:
        images = list(rgb.permute(0, 3, 1, 2).float().div(255))
        return sum(net(images, instance_targets(sem, inst)).values())
    return net, loss


def trained_detector(args: argparse.Namespace, path: Path) -> Detector:
    """Return the backend that runs checkpoint ``path`` of ``args.architecture``."""
    if args.architecture == MASKRCNN:
        return MaskRCNNDetector(path, score_threshold=args.score_threshold,
                                min_size=args.height, max_size=args.width)
    return LearnedDetector(path, args.architecture)


def train(args: argparse.Namespace) -> None:
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    camera = Camera(args.width, args.height)
    cache = Path(args.cache)
    data = cached_frames(cache, "train", args.domain, args.frames, camera, args.seed)
    val = cached_frames(cache, "val", args.val_domain, args.val_frames, camera, args.seed + 1)
    maskrcnn = args.architecture == MASKRCNN
    net, loss_of = (maskrcnn_trainee if maskrcnn else segmentation_trainee)(args, data)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    manifest = make_manifest(args.architecture, (args.height, args.width), args.domain,
                             categories=FINETUNED_LABELS if maskrcnn else LABELS)
    progress = out.with_name(out.name + ".progress")  # out itself exists once trained
    start, resume = 0, progress if progress.exists() else out if out.exists() else None
    if resume is not None:
        ckpt = torch.load(resume, weights_only=True)
        start = ckpt["step"]
        if resume == out and start >= args.steps:
            print(f"{out} is trained to step {start} >= --steps {args.steps}: nothing to do")
            return
        net.load_state_dict(ckpt["model"])
        print(f"resumed {resume} at step {start}")
    elif args.init:
        load_matching(net, args.init)
    opt = torch.optim.AdamW([p for p in net.parameters() if p.requires_grad], lr=args.lr,
                            weight_decay=1e-4)
    if "optimizer" in (ckpt if start else {}):
        opt.load_state_dict(ckpt["optimizer"])
    elif start:
        print(f"{resume} holds no optimizer state (a trained net): AdamW starts afresh")
    g = torch.Generator().manual_seed(args.seed + start)
    net.train()
    t0 = time.time()
    bar = tqdm(range(start, args.steps), initial=start, total=args.steps, desc="train")
    for step in bar:
        idx = torch.randint(len(data["rgb"]), (args.batch,), generator=g)
        rgb, sem, inst = data["rgb"][idx], data["semantic"][idx], data["instance"][idx]
        if torch.rand((), generator=g) < 0.5:
            rgb, sem, inst = rgb.flip(2), sem.flip(2), inst.flip(2)
        loss = loss_of(rgb, sem, inst)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if (step + 1) % args.ckpt_every == 0 or step + 1 == args.steps:
            bar.set_postfix(loss=f"{loss.item():.3f}")  # one host sync per checkpoint
            save_checkpoint(progress, net, manifest, optimizer=opt.state_dict(),
                            step=step + 1)
    print(f"trained to step {args.steps} in {time.time() - t0:.0f} s")
    scores = evaluate(trained_detector(args, progress), val)
    manifest["val_miou"] = round(float(scores["miou"]), 4)
    save_checkpoint(out, net, manifest, step=args.steps)  # weights only: a third the size
    progress.unlink()
    report_quality(out, f"{out.name}: {args.architecture} trained on domain {args.domain} "
                   f"({args.frames} frames, {args.steps} steps x {args.batch}), evaluated "
                   f"on {args.val_frames} val frames of domain {args.val_domain}", scores,
                   args.table)


def add_data_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options every detector-training recipe shares: the appearance domains, the
    rendered frames (train and val counts, size, cache), seed, threads and quality table."""
    p.add_argument("--domain", default="A", choices=["A", "B"], help="train appearance")
    p.add_argument("--val-domain", default="A", choices=["A", "B"])
    p.add_argument("--frames", type=int, default=1600)
    p.add_argument("--val-frames", type=int, default=320)
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=120)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--cache", default="outputs/detector_frames")
    p.add_argument("--table", default=None, help="append the quality table to this file")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_data_arguments(p)
    p.add_argument("--out", default="outputs/detector_A.pt")
    p.add_argument("--architecture", default="lraspp_mobilenet_v3_large",
                   choices=[*ARCHITECTURES, MASKRCNN])
    p.add_argument("--init", default=None,
                   help="initial weights (e.g. a COCO Mask R-CNN state dict); matching "
                        "tensors are loaded")
    p.add_argument("--score-threshold", type=float, default=0.5,
                   help="maskrcnn: detection score kept at evaluation")
    p.add_argument("--steps", type=int, default=400)
    p.add_argument("--batch", type=int, default=8)
    p.add_argument("--lr", type=float, default=2e-3)
    p.add_argument("--ckpt-every", type=int, default=50)
    train(p.parse_args(argv))


if __name__ == "__main__":
    main()
