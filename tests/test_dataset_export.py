"""Exported YOLO-seg labels and COCO json of a constructed frame with known instances:
polygons give the masks back, category ids and names are torchnav's, ids are consistent."""

import json

import cv2
import numpy as np
import pytest
import torch

from torchnav.categories import BACKGROUND, CATEGORIES, OTHER, category_id
from torchnav.perception.dataset_export import (
    write_coco_dataset,
    write_yolo_dataset,
)

H, W = 30, 40


def _frame() -> dict[str, torch.Tensor]:
    """Two frames: the first holds a chair box, an L-shaped couch, a bed split in two by
    a pole, a tv with a cup in front of it, a one-pixel-thin bottle, a 2-pixel clock (too
    small), an "other" shelf; the second frame holds nothing."""
    sem = torch.full((2, H, W), BACKGROUND)
    inst = torch.zeros(2, H, W, dtype=torch.int32)

    def put(cat: int, iid: int, rows: slice, cols: slice) -> None:
        sem[0, rows, cols], inst[0, rows, cols] = cat, iid

    put(category_id("chair"), 1, slice(2, 8), slice(1, 6))
    put(category_id("couch"), 2, slice(10, 20), slice(1, 4))
    put(category_id("couch"), 2, slice(17, 20), slice(4, 12))        # the L's foot
    put(category_id("bed"), 3, slice(22, 28), slice(2, 16))
    put(BACKGROUND, 0, slice(22, 28), slice(8, 10))                   # a pole in front
    put(category_id("tv"), 4, slice(2, 12), slice(20, 32))
    put(category_id("cup"), 5, slice(5, 8), slice(24, 27))            # a hole in the tv
    put(category_id("bottle"), 6, slice(15, 16), slice(20, 26))       # 1 x 6 pixels
    put(category_id("clock"), 7, slice(15, 16), slice(30, 32))        # 2 pixels: dropped
    put(OTHER, 8, slice(22, 28), slice(30, 38))
    rgb = torch.randint(0, 256, (2, H, W, 3), dtype=torch.uint8)
    return {"rgb": rgb, "semantic": sem, "instance": inst}


# category -> its expected mask (holes filled), and its number of connected components
EXPECTED = {"chair": 1, "couch": 1, "bed": 2, "tv": 1, "cup": 1, "bottle": 1}


def _filled(frame: dict, name: str) -> np.ndarray:
    """The category's mask in frame 0 with holes filled (what an outline encodes)."""
    mask = (frame["semantic"][0] == category_id(name)).numpy().astype(np.uint8)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    out = np.zeros_like(mask)
    cv2.drawContours(out, contours, -1, 1, thickness=cv2.FILLED)
    return out.astype(bool)


def _raster(polygons: list[np.ndarray]) -> np.ndarray:
    out = np.zeros((H, W), np.uint8)
    cv2.fillPoly(out, [np.round(p).astype(np.int32) for p in polygons], 1)
    return out.astype(bool)


def _within_a_pixel(got: np.ndarray, want: np.ndarray) -> bool:
    """Every pixel where ``got`` and ``want`` differ is within one pixel of ``want``'s edge."""
    k = np.ones((3, 3), np.uint8)
    band = cv2.dilate(want.astype(np.uint8), k) != cv2.erode(want.astype(np.uint8), k)
    return bool(((got != want) <= band).all())


def test_yolo_labels_round_trip_to_the_masks(tmp_path):
    frame = _frame()
    data = write_yolo_dataset(tmp_path, {"train": frame, "val": frame})
    text = data.read_text()
    assert text.startswith("train: images/train\nval: images/val\nnames:\n")
    assert "path:" not in text  # the yaml's folder is the root: the dataset can move
    for i, name in enumerate(CATEGORIES):
        assert f"  {i}: {name}\n" in text
    assert (tmp_path / "images/val/000001.png").exists()
    assert (tmp_path / "labels/train/000001.txt").read_text() == ""   # no instance
    lines = [line.split() for line in
             (tmp_path / "labels/train/000000.txt").read_text().splitlines()]
    per_class: dict[str, list[np.ndarray]] = {}
    for line in lines:
        assert len(line) >= 7 and (len(line) - 1) % 2 == 0           # >= 3 points
        xy = np.array(line[1:], dtype=np.float64).reshape(-1, 2)
        assert (xy >= 0).all() and (xy <= 1).all()
        per_class.setdefault(CATEGORIES[int(line[0])], []).append(xy * [W, H])
    assert {k: len(v) for k, v in per_class.items()} == EXPECTED     # no clock, no shelf
    for name, polygons in per_class.items():
        assert (_raster(polygons) == _filled(frame, name)).all(), name


def test_ultralytics_accepts_the_labels(tmp_path):
    pytest.importorskip("ultralytics")
    from ultralytics.data.utils import verify_image_label

    write_yolo_dataset(tmp_path, {"train": _frame()})
    out = verify_image_label((str(tmp_path / "images/train/000000.png"),
                              str(tmp_path / "labels/train/000000.txt"), "", False,
                              len(CATEGORIES), 0, 0, False))
    lb, segments, corrupt = out[1], out[3], out[8]
    assert corrupt == 0 and len(segments) == sum(EXPECTED.values())
    assert sorted(CATEGORIES[int(c)] for c in set(lb[:, 0])) == sorted(EXPECTED)


def test_coco_json_ids_boxes_and_polygons(tmp_path):
    frame = _frame()
    root = write_coco_dataset(tmp_path, {"train": frame, "valid": frame})
    coco = json.loads((root / "train/_annotations.coco.json").read_text())
    assert (root / "valid/_annotations.coco.json").exists() and (root / "valid/000000.png").exists()
    assert [c["name"] for c in coco["categories"]] == list(CATEGORIES)
    assert [c["id"] for c in coco["categories"]] == list(range(1, len(CATEGORIES) + 1))
    assert [im["id"] for im in coco["images"]] == [1, 2]
    assert coco["images"][0] == {"id": 1, "file_name": "000000.png", "height": H, "width": W}
    anns = coco["annotations"]
    assert [a["id"] for a in anns] == list(range(1, len(anns) + 1))
    assert {a["image_id"] for a in anns} == {1}
    names = {coco["categories"][a["category_id"] - 1]["name"]: a for a in anns}
    assert sorted(names) == sorted(EXPECTED) and len(anns) == len(EXPECTED)
    assert names["chair"]["bbox"] == [1.0, 2.0, 5.0, 6.0] and names["chair"]["area"] == 30
    assert names["couch"]["area"] == 10 * 3 + 3 * 8
    assert len(names["bed"]["segmentation"]) == 2                     # one annotation
    for name, ann in names.items():
        polygons = [np.array(p).reshape(-1, 2) - 0.5 for p in ann["segmentation"]]
        got, want = _raster(polygons), _filled(frame, name)
        assert _within_a_pixel(got, want), name
        ys, xs = np.nonzero(frame["semantic"][0].numpy() == category_id(name))
        x, y, w, h = ann["bbox"]
        assert (x, y, x + w, y + h) == (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)


def test_coco_polygons_decode_with_pycocotools(tmp_path):
    mask_util = pytest.importorskip("pycocotools.mask")
    frame = _frame()
    root = write_coco_dataset(tmp_path, {"train": frame})
    coco = json.loads((root / "train/_annotations.coco.json").read_text())
    for ann in coco["annotations"]:
        name = CATEGORIES[ann["category_id"] - 1]
        rle = mask_util.merge(mask_util.frPyObjects(ann["segmentation"], H, W))
        assert _within_a_pixel(mask_util.decode(rle).astype(bool), _filled(frame, name)), name


def test_coco_refuses_an_unknown_split(tmp_path):
    with pytest.raises(ValueError, match="'val'"):
        write_coco_dataset(tmp_path, {"val": _frame()})
