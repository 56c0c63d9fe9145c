"""instance_targets: boxes, labels and masks of rendered instances on known frames."""

import torch

from torchnav.categories import BACKGROUND, OTHER
from torchnav.perception.instance_targets import instance_targets


def _frames() -> tuple[torch.Tensor, torch.Tensor]:
    sem = torch.full((2, 6, 8), BACKGROUND)
    inst = torch.zeros(2, 6, 8, dtype=torch.long)
    sem[0, 0:2, 0:3], inst[0, 0:2, 0:3] = 3, 11   # bed, rows 0-1, cols 0-2
    sem[0, 3:6, 5:8], inst[0, 3:6, 5:8] = 5, 4    # tv, rows 3-5, cols 5-7
    sem[0, 4, 0:2], inst[0, 4, 0:2] = 0, 9        # chair of 2 pixels: too small
    sem[0, 2:4, 3:5], inst[0, 2:4, 3:5] = OTHER, 2  # furniture outside the categories
    return sem, inst


def test_boxes_labels_and_masks_of_known_instances():
    sem, inst = _frames()
    t = instance_targets(sem, inst)
    assert len(t) == 2
    order = t[0]["labels"].argsort()
    assert t[0]["labels"][order].tolist() == [4, 6]  # bed (3) + 1, tv (5) + 1
    assert t[0]["boxes"][order].tolist() == [[0.0, 0.0, 3.0, 2.0], [5.0, 3.0, 8.0, 6.0]]
    assert t[0]["masks"][order].sum((1, 2)).tolist() == [6, 9]
    assert t[0]["masks"].dtype == torch.uint8
    assert bool((t[0]["masks"][order[1]] == (inst[0] == 4)).all())


def test_min_pixels_and_empty_frames():
    sem, inst = _frames()
    small = instance_targets(sem, inst, min_pixels=2)[0]
    assert 1 in small["labels"].tolist()  # the 2-pixel chair is kept now
    empty = instance_targets(sem, inst)[1]
    assert empty["boxes"].shape == (0, 4) and empty["labels"].shape == (0,)
    assert empty["masks"].shape == (0, 6, 8)
