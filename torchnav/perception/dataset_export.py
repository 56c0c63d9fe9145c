"""Rendered frames as the datasets detector libraries train on: YOLO-seg and COCO.

A frame's instances are those of :func:`~torchnav.perception.instance_targets.instance_targets`
(objects of the 15 categories with enough visible pixels; "other" furniture and
structure are no instance). Each instance becomes the outer contours of its connected
components (``cv2.findContours`` through pixel centres; holes are filled, as in a
polygon export of any labelling tool).

* :func:`write_yolo_dataset`: ultralytics' segmentation layout, ``images/<split>/*.png``
  and ``labels/<split>/*.txt`` with one line ``class x1 y1 x2 y2 ...`` per component
  (coordinates divided by the frame's width and height; class = torchnav category id),
  and ``data.yaml`` naming the splits and torchnav's categories, so a model trained on
  it maps onto torchnav by name (:func:`~torchnav.perception.yolo_detector.yolo_label_map`).
  It has no ``path`` key: ultralytics then takes the yaml's folder as the dataset root,
  so the folder can be moved.
* :func:`write_coco_dataset`: Roboflow's COCO layout that RF-DETR's ``train`` reads,
  ``<split>/*.png`` beside ``<split>/_annotations.coco.json`` (splits ``train``,
  ``valid``, ``test``); an annotation per instance with all its polygons, category id =
  torchnav id + 1, names = torchnav's categories.

>>> import torch, tempfile, json
>>> sem = torch.full((1, 6, 8), 16); inst = torch.zeros(1, 6, 8, dtype=torch.long)
>>> sem[0, 1:4, 2:6] = 5; inst[0, 1:4, 2:6] = 3              # a tv, 3 x 4 pixels
>>> frames = {"rgb": torch.zeros(1, 6, 8, 3, dtype=torch.uint8), "semantic": sem,
...           "instance": inst}
>>> root = Path(tempfile.mkdtemp())
>>> _ = write_yolo_dataset(root / "yolo", {"train": frames})
>>> (root / "yolo/labels/train/000000.txt").read_text().split()[0]
'5'
>>> coco = json.loads((write_coco_dataset(root / "coco", {"train": frames})
...                    / "train/_annotations.coco.json").read_text())
>>> ann = coco["annotations"][0]
>>> ann["category_id"], ann["bbox"], ann["area"]
(6, [2.0, 1.0, 4.0, 3.0], 12)
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import torch

from torchnav.categories import CATEGORIES
from torchnav.perception.instance_targets import instance_targets

COCO_SPLITS = ("train", "valid", "test")
Frames = dict[str, torch.Tensor]  # rgb (N, H, W, 3) uint8, semantic / instance (N, H, W)


def mask_polygons(mask: np.ndarray) -> list[np.ndarray]:
    """Return (K, 2) float x, y pixel-centre outlines of ``mask``'s connected components.

    ``cv2.fillPoly`` of the outlines gives the mask back with holes filled. A component
    one pixel thin gets its outline's points repeated up to 3 (a closed degenerate ring),
    which both exporters' readers accept.
    """
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL,
                                   cv2.CHAIN_APPROX_SIMPLE)
    polygons = []
    for c in contours:
        pts = c[:, 0, :].astype(np.float64)
        if len(pts) < 3:
            pts = np.concatenate([pts, pts[::-1], pts])[:3]
        polygons.append(pts)
    return polygons


def frame_instances(frames: Frames, min_pixels: int = 4):
    """Yield, per frame, a list of (category id, (x1, y1, x2, y2) box, pixel area,
    polygons) of its instances."""
    targets = instance_targets(frames["semantic"], frames["instance"], min_pixels)
    for t in targets:
        yield [(int(label) - 1, [float(v) for v in box], int(m.sum()),
                mask_polygons(m.numpy()))
               for label, box, m in zip(t["labels"], t["boxes"], t["masks"], strict=True)]


def _write_image(path: Path, rgb: torch.Tensor) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb.numpy(), cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {path}")


def write_yolo_dataset(root: str | Path, splits: dict[str, Frames]) -> Path:
    """Write ``splits`` (e.g. ``{"train": ..., "val": ...}``) under ``root`` in ultralytics'
    segmentation layout; return the path of its ``data.yaml``."""
    root = Path(root)
    for split, frames in splits.items():
        h, w = frames["rgb"].shape[1:3]
        scale = np.array([w, h], dtype=np.float64)
        (root / "labels" / split).mkdir(parents=True, exist_ok=True)
        for i, instances in enumerate(frame_instances(frames)):
            _write_image(root / "images" / split / f"{i:06d}.png", frames["rgb"][i])
            lines = [f"{cat} " + " ".join(f"{v:.6f}" for v in (poly / scale).reshape(-1))
                     for cat, _, _, polygons in instances for poly in polygons]
            (root / "labels" / split / f"{i:06d}.txt").write_text(
                "".join(line + "\n" for line in lines))
    names = "".join(f"  {i}: {name}\n" for i, name in enumerate(CATEGORIES))
    data = root / "data.yaml"
    data.write_text("".join(f"{s}: images/{s}\n" for s in splits) + "names:\n" + names)
    return data


def coco_annotations(frames: Frames) -> dict:
    """Return the COCO instance-segmentation dict of ``frames`` (file names
    ``000000.png`` ..., ids from 1, polygons in COCO's continuous pixel coordinates)."""
    h, w = frames["rgb"].shape[1:3]
    images, annotations = [], []
    for i, instances in enumerate(frame_instances(frames)):
        images.append({"id": i + 1, "file_name": f"{i:06d}.png", "height": int(h),
                       "width": int(w)})
        for cat, (x1, y1, x2, y2), area, polygons in instances:
            annotations.append({
                "id": len(annotations) + 1, "image_id": i + 1, "category_id": cat + 1,
                "bbox": [x1, y1, x2 - x1, y2 - y1], "area": area, "iscrowd": 0,
                "segmentation": [(p + 0.5).reshape(-1).round(2).tolist() for p in polygons]})
    categories = [{"id": i + 1, "name": name, "supercategory": "none"}
                  for i, name in enumerate(CATEGORIES)]
    return {"images": images, "annotations": annotations, "categories": categories}


def write_coco_dataset(root: str | Path, splits: dict[str, Frames]) -> Path:
    """Write ``splits`` (keys among ``train``, ``valid``, ``test``) under ``root`` in
    Roboflow's COCO layout; return ``root``."""
    unknown = set(splits) - set(COCO_SPLITS)
    if unknown:
        raise ValueError(f"splits {sorted(unknown)}: RF-DETR's COCO layout has only {COCO_SPLITS}")
    root = Path(root)
    for split, frames in splits.items():
        for i, rgb in enumerate(frames["rgb"]):
            _write_image(root / split / f"{i:06d}.png", rgb)
        (root / split / "_annotations.coco.json").write_text(
            json.dumps(coco_annotations(frames)))
    return root
