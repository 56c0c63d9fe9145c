"""rfdetr backend: an untrained RF-DETR-Seg Nano goes through the adapter (output format,
thresholds); detections are mapped by class name and painted by score; bad options and
checkpoints are refused."""

from types import SimpleNamespace

import numpy as np
import pytest
import torch
from torchrl.envs import Compose, TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchnav.categories import BACKGROUND, CATEGORIES, category_id
from torchnav.perception.detect import Detect
from torchnav.perception.rfdetr_detector import RFDETRDetector, rfdetr_category_ids
from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD

pytest.importorskip("rfdetr")


@pytest.fixture(scope="module")
def rfdetr() -> RFDETRDetector:
    torch.manual_seed(0)
    return RFDETRDetector(untrained=True, score_threshold=0.0)


def test_untrained_model_output_format_and_thresholds(rfdetr):
    rgb = torch.randint(0, 256, (2, 30, 40, 3), dtype=torch.uint8)
    sem = rfdetr(rgb)
    assert sem.shape == (2, 30, 40) and sem.dtype == torch.long
    assert int(sem.min()) >= 0 and int(sem.max()) <= BACKGROUND
    rfdetr.score_threshold = 1.0
    try:
        assert (rfdetr(rgb) == BACKGROUND).all()
    finally:
        rfdetr.score_threshold = 0.0


def _detections(names, scores, boxes, h=6, w=8):
    masks = np.zeros((len(names), h, w), bool)
    for m, (y0, y1, x0, x1) in zip(masks, boxes, strict=True):
        m[y0:y1, x0:x1] = True
    return SimpleNamespace(mask=masks, confidence=np.array(scores, np.float32),
                           data={"class_name": np.array(names, dtype=object)})


def test_detections_mapped_by_name_and_painted_by_score(rfdetr, monkeypatch):
    dets = [_detections(["bed", "couch", "cat", "chair"], [0.9, 0.95, 0.99, 0.2],
                        [(0, 4, 0, 4), (2, 6, 2, 6), (0, 6, 6, 8), (5, 6, 0, 2)])]
    monkeypatch.setattr(rfdetr.model, "predict", lambda images, **kw: dets[0])
    monkeypatch.setattr(rfdetr, "score_threshold", 0.5)
    sem = rfdetr(torch.zeros(1, 6, 8, 3, dtype=torch.uint8))[0]
    bed, couch = category_id("bed"), category_id("couch")
    assert sem[0, 0] == bed and sem[1, 3] == bed  # bed alone
    assert sem[2, 2] == couch and sem[3, 3] == couch  # overlap: the couch scores higher
    assert sem[0, 7] == BACKGROUND  # a cat is no torchnav category
    assert sem[5, 0] == BACKGROUND  # the chair is below the threshold


def test_category_ids_by_name():
    ids = rfdetr_category_ids(["chair", "potted plant", "dining table", "person"])
    assert ids.tolist() == [0, 2, 6, BACKGROUND]


def test_checkpoint_class_names_decide_the_mapping(tmp_path):
    import rfdetr

    torch.manual_seed(0)
    net = rfdetr.RFDETRSegNano(pretrain_weights=None, num_classes=len(CATEGORIES))
    path = tmp_path / "torchnav-rfdetr.pth"  # the layout rfdetr's trainer writes
    torch.save({"model": net.model.model.state_dict(),
                "args": {"class_names": list(CATEGORIES)}}, path)
    det = RFDETRDetector(path, score_threshold=0.0)
    assert det.model.class_names == list(CATEGORIES)
    sem = det(torch.randint(0, 256, (1, 30, 40, 3), dtype=torch.uint8))
    assert (sem != BACKGROUND).any()  # at threshold 0 every class index is a category
    assert set(sem.unique().tolist()) <= set(range(len(CATEGORIES))) | {BACKGROUND}


def test_bad_options_are_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="checkpoint="):
        RFDETRDetector(tmp_path / "rf-detr-seg-nano.pt")  # never downloaded
    with pytest.raises(ValueError, match="model_size='huge'"):
        RFDETRDetector(untrained=True, model_size="huge")
    with pytest.raises(ValueError, match="checkpoint=None"):
        Detect("rfdetr")
    with pytest.raises(ValueError, match="score_threshold"):
        RFDETRDetector(untrained=True, score_threshold=-0.1)


def test_rfdetr_in_a_rendered_chain(rfdetr):
    env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=1),
                         Compose(RenderRGBD(Camera(40, 30)), Detect(rfdetr)))
    check_env_specs(env)
