"""yolo backend: an untrained YOLO11-seg built from its yaml goes through the adapter
(output format, class mapping, thresholds); bad checkpoints are refused."""

import pytest
import torch
from torchrl.envs import Compose, TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchnav.categories import BACKGROUND, CATEGORIES, category_id
from torchnav.perception.detect import Detect
from torchnav.perception.yolo_detector import YoloDetector, yolo_label_map
from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD

pytest.importorskip("ultralytics")


@pytest.fixture(scope="module")
def yolo(tmp_path_factory) -> YoloDetector:
    """An untrained YOLO11n-seg over torchnav's 15 categories, saved as ultralytics does."""
    from ultralytics.nn.tasks import SegmentationModel

    torch.manual_seed(0)
    net = SegmentationModel("yolo11n-seg.yaml", nc=len(CATEGORIES), verbose=False)
    net.names = dict(enumerate(CATEGORIES))
    path = tmp_path_factory.mktemp("yolo") / "torchnav-seg.pt"
    torch.save({"model": net}, path)
    return YoloDetector(path, score_threshold=0.0)


def test_untrained_model_output_format_and_thresholds(yolo):
    rgb = torch.randint(0, 256, (2, 48, 72, 3), dtype=torch.uint8)  # not a stride multiple
    sem = yolo(rgb)
    assert sem.shape == (2, 48, 72) and sem.dtype == torch.long
    mapped = set(yolo.label_map.tolist())
    assert set(sem.unique().tolist()) <= mapped
    assert (sem != BACKGROUND).any()  # at threshold 0 the random net's masks are painted
    yolo.score_threshold = 1.0
    try:
        assert (yolo(rgb) == BACKGROUND).all()
    finally:
        yolo.score_threshold = 0.0


def test_class_mapping():
    coco = yolo_label_map({i: str(i) for i in range(80)})  # an untrained COCO-sized net
    assert coco[56] == category_id("chair") and coco[59] == category_id("bed")
    assert coco[39] == category_id("bottle") and coco[0] == BACKGROUND  # person
    assert (coco != BACKGROUND).sum() == 15
    named = yolo_label_map({0: "potted plant", 1: "person", 2: "toilet"})
    assert named.tolist() == [category_id("potted plant"), BACKGROUND, category_id("toilet")]


def test_model_yaml_builds_a_coco_model():
    coco = YoloDetector("yolo11n-seg.yaml")
    assert len(coco.names) == 80 and coco.label_map[56] == category_id("chair")


def test_bad_checkpoints_are_refused():
    with pytest.raises(ValueError, match="checkpoint=None"):
        Detect("yolo")
    with pytest.raises(ValueError, match="DetectionModel"):
        YoloDetector("yolo11n.yaml")  # a detection model, no masks
    with pytest.raises(ValueError, match="score_threshold"):
        YoloDetector("yolo11n-seg.yaml", score_threshold=1.5)


def test_in_a_rendered_chain(yolo):
    env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=1),
                         Compose(RenderRGBD(Camera(40, 30)), Detect(yolo)))
    check_env_specs(env)
