"""learned / maskrcnn / yolo / rfdetr backends: checkpoints, manifests, adapter, errors."""

import importlib.util

import pytest
import torch
from torchrl.envs import Compose, TransformedEnv
from torchrl.envs.utils import check_env_specs
from torchvision.models.detection import maskrcnn_resnet50_fpn

from torchnav.categories import BACKGROUND, category_id
from torchnav.perception.detect import Detect, make_detector
from torchnav.perception.learned_detector import (
    LABELS,
    LearnedDetector,
    build_network,
    make_manifest,
    save_checkpoint,
)
from torchnav.perception.maskrcnn_detector import (
    MaskRCNNDetector,
    coco_label_map,
    detections_to_semantic,
    finetuned_label_map,
)
from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD

ARCH = "lraspp_mobilenet_v3_large"


@pytest.fixture(scope="module")
def learned_ckpt(tmp_path_factory):
    path = tmp_path_factory.mktemp("learned") / "det.pt"
    torch.manual_seed(0)
    save_checkpoint(path, build_network(ARCH), make_manifest(ARCH, (24, 32), "B", 0.1))
    return path


def test_learned_output_format_and_manifest(learned_ckpt):
    det = make_detector("learned", checkpoint=learned_ckpt)
    rgb = torch.randint(0, 256, (2, 12, 16, 3), dtype=torch.uint8)
    sem = det(rgb)
    assert sem.shape == (2, 12, 16) and sem.dtype == torch.int64
    assert int(sem.min()) >= 0 and int(sem.max()) <= BACKGROUND
    assert det.manifest["appearance_domain"] == "B" and det.manifest["categories"] == list(LABELS)



def test_learned_score_threshold_blanks_unsure_pixels_to_background(learned_ckpt):
    rgb = torch.randint(0, 256, (2, 12, 16, 3), dtype=torch.uint8)
    plain = make_detector("learned", checkpoint=learned_ckpt)
    prob, label = plain.logits(rgb).softmax(1).max(1)  # the reference: per-pixel confidence
    cut = float(prob.median())  # half the pixels fall below it
    sure = make_detector("learned", checkpoint=learned_ckpt, score_threshold=cut)
    assert torch.equal(plain(rgb), label)  # 0 (the default): every argmax kept
    out = sure(rgb)
    assert torch.equal(out, torch.where(prob >= cut, label, BACKGROUND))
    assert 0 < int((out != label).sum()) < label.numel()  # some blanked, not all
    with pytest.raises(ValueError, match="score_threshold=1.5 must lie in"):
        LearnedDetector(learned_ckpt, score_threshold=1.5)

@pytest.mark.parametrize("field,value", [("architecture", "fcn_resnet50"),
                                         ("categories", list(LABELS[::-1]))])
def test_learned_manifest_mismatch_names_the_field(tmp_path, field, value):
    manifest = {**make_manifest(ARCH, (24, 32), "A"), field: value}
    path = tmp_path / "bad.pt"
    torch.save({"model": {}, "manifest": manifest}, path)
    with pytest.raises(ValueError, match=field):
        LearnedDetector(path)


def test_learned_unknown_architecture():
    with pytest.raises(ValueError, match="architecture='nope'"):
        build_network("nope")


def test_coco_mapping_follows_semexp_contiguous_indices():
    lut = coco_label_map()
    # torchvision labels are the original COCO ids: chair 62, tv 72, cup 47, bottle 44
    assert lut[62] == category_id("chair") and lut[72] == category_id("tv")
    assert lut[47] == category_id("cup") and lut[44] == category_id("bottle")
    assert lut[1] == BACKGROUND  # person
    assert int((lut != BACKGROUND).sum()) == 15


def _out(scores, labels, masks):
    return {"scores": torch.tensor(scores), "labels": torch.tensor(labels),
            "boxes": torch.zeros(len(scores), 4), "masks": torch.stack(masks)[:, None]}


def test_detections_threshold_overlap_and_unmapped_labels():
    left = torch.zeros(4, 6)
    left[:, :4] = 1.0
    right = torch.zeros(4, 6)
    right[:, 2:] = 0.9
    person = torch.ones(4, 6)
    out = _out([0.6, 0.8, 0.99], [62, 65, 1], [left, right, person])  # chair, bed, person
    sem = detections_to_semantic([out, _out([0.6], [62], [left])], coco_label_map(), 0.7, 4, 6)
    bed = category_id("bed")
    assert sem[0].tolist() == [[BACKGROUND] * 2 + [bed] * 4] * 4  # chair below threshold
    sem = detections_to_semantic([out], coco_label_map(), 0.5, 4, 6)
    assert sem[0, 0].tolist() == [0, 0, bed, bed, bed, bed]  # higher score wins the overlap
    assert sem.dtype == torch.int64


def test_finetuned_labels_are_categories_shifted_by_one():
    sem = detections_to_semantic([_out([0.9], [4], [torch.ones(2, 2)])], finetuned_label_map(),
                                 0.5, 2, 2)
    assert (sem == category_id("bed")).all()  # label 4 = category 3


@pytest.fixture(scope="module")
def maskrcnn(tmp_path_factory):
    """A MaskRCNNDetector loaded from an untrained COCO-shaped (91 labels) checkpoint."""
    path = tmp_path_factory.mktemp("maskrcnn") / "coco_untrained.pt"
    torch.manual_seed(0)
    model = maskrcnn_resnet50_fpn(weights=None, weights_backbone=None, num_classes=91)
    torch.save(model.state_dict(), path)
    return Detect("maskrcnn", checkpoint=path, score_threshold=0.5, min_size=30,
                  max_size=40).detector


def test_maskrcnn_untrained_model_runs(maskrcnn):
    with torch.no_grad():
        sem = maskrcnn(torch.randint(0, 256, (1, 30, 40, 3), dtype=torch.uint8))
    assert sem.shape == (1, 30, 40) and int(sem.max()) <= BACKGROUND


class _Stub(torch.nn.Module):
    """Stands in for the network: records its inputs, sees a tv in the top half."""

    def __init__(self):
        super().__init__()
        self.seen = []

    def forward(self, images):
        self.seen.append([tuple(i.shape) for i in images])
        mask = torch.zeros(12, 16)
        mask[:6] = 1.0
        return [_out([0.9], [72], [mask]) for _ in images]


def test_maskrcnn_adapter_with_stubbed_model(maskrcnn, monkeypatch):
    stub = _Stub()
    monkeypatch.setattr(maskrcnn, "model", stub)
    sem = maskrcnn(torch.zeros(2, 12, 16, 3, dtype=torch.uint8))
    assert stub.seen == [[(3, 12, 16)] * 2]  # CHW float images, one per frame
    assert sem.shape == (2, 12, 16)
    assert (sem[:, :6] == category_id("tv")).all() and (sem[:, 6:] == BACKGROUND).all()


def test_maskrcnn_needs_a_checkpoint_and_known_label_count(tmp_path):
    with pytest.raises(ValueError, match="checkpoint=None"):
        Detect("maskrcnn")
    path = tmp_path / "odd.pt"
    torch.save({"roi_heads.box_predictor.cls_score.weight": torch.zeros(5, 1)}, path)
    with pytest.raises(ValueError, match="num_classes=5"):
        MaskRCNNDetector(path)
    with pytest.raises(ValueError, match="score_threshold"):
        MaskRCNNDetector(path, score_threshold=2.0)


@pytest.mark.parametrize("backend,extra", [("yolo", "yolo"), ("rfdetr", "rfdetr")])
def test_optional_backends_name_their_pip_extra(backend, extra, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",  # as if the extra were not installed
                        lambda name, *a: None if name in ("ultralytics", "rfdetr") else
                        real(name, *a))
    with pytest.raises(ImportError, match=rf"pip install torchnav\[{extra}\]"):
        Detect(backend, checkpoint="model.pt")


def test_learned_in_a_rendered_chain(learned_ckpt):
    env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=1),
                         Compose(RenderRGBD(Camera(40, 30)), Detect("learned",
                                                                    checkpoint=learned_ckpt)))
    check_env_specs(env)  # frames of 40x30 go through the network at its 32x24
