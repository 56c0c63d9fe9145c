"""recipes/train_detector.py: frames of the asked domain, checkpoint manifest, resume; the
quality file beside the checkpoint (and recipes/detector_quality.py)."""

import importlib.util
from pathlib import Path

import pytest
import torch
from torchvision.models.detection import maskrcnn_resnet50_fpn

from torchnav.categories import BACKGROUND
from torchnav.perception.detect import Detect
from torchnav.perception.detector_frames import render_frames
from torchnav.perception.detector_quality import read_quality
from torchnav.perception.learned_detector import LABELS
from torchnav.perception.maskrcnn_detector import FINETUNED_LABELS
from torchnav.sim.camera import Camera

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("train_detector",
                                               ROOT / "recipes" / "train_detector.py")
td = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(td)
_spec = importlib.util.spec_from_file_location("detector_quality",
                                               ROOT / "recipes" / "detector_quality.py")
dq = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(dq)


def test_render_frames_shapes():
    frames = render_frames("train", "B", 3, Camera(16, 12), seed=0, num_envs=1, walk=3)
    assert frames["rgb"].shape == (3, 12, 16, 3) and frames["semantic"].shape == (3, 12, 16)
    assert frames["instance"].shape == (3, 12, 16)
    assert int(frames["semantic"].max()) <= BACKGROUND
    assert bool(((frames["instance"] > 0) | (frames["semantic"] == BACKGROUND)).all())


def test_class_weights_favour_rare_labels():
    sem = torch.full((1, 10, 10), BACKGROUND)
    sem[0, 0, :2] = 0
    w = td.class_weights(sem)
    assert w.shape == (len(LABELS),) and w[0] > w[BACKGROUND] and w[5] == 1.0


def _fake_cache(cache: Path, split: str, domain: str, n: int, seed: int) -> None:
    """Random frames, each with one tv instance (a bright box) on top of the noise."""
    g = torch.Generator().manual_seed(seed)
    cache.mkdir(exist_ok=True)
    rgb = torch.randint(0, 256, (n, 24, 32, 3), dtype=torch.uint8, generator=g)
    sem = torch.randint(0, 17, (n, 24, 32), dtype=torch.uint8, generator=g)
    inst = torch.zeros(n, 24, 32, dtype=torch.int32)
    rgb[:, 6:14, 8:20], sem[:, 6:14, 8:20], inst[:, 6:14, 8:20] = 250, 5, 1
    torch.save({"rgb": rgb, "semantic": sem, "instance": inst},
               cache / f"frames_{split}_{domain}_{n}_32x24_s{seed}.pt")


def test_train_writes_manifest_and_resumes(tmp_path, capsys):
    cache = tmp_path / "cache"
    _fake_cache(cache, "train", "B", 8, 0)
    _fake_cache(cache, "val", "A", 4, 1)
    out, table = tmp_path / "det.pt", tmp_path / "quality.txt"
    args = ["--domain", "B", "--out", str(out), "--frames", "8", "--val-frames", "4",
            "--width", "32", "--height", "24", "--batch", "2", "--ckpt-every", "1",
            "--cache", str(cache), "--table", str(table)]
    _train(args + ["--steps", "2"])
    ckpt = torch.load(out, weights_only=True)
    assert ckpt["step"] == 2 and ckpt["manifest"]["appearance_domain"] == "B"
    assert ckpt["manifest"]["input_size"] == [24, 32]
    assert 0.0 <= ckpt["manifest"]["val_miou"] <= 1.0
    progress = tmp_path / "det.pt.progress"
    assert not progress.exists()  # the progress file is gone once the net is trained
    _train(args + ["--steps", "2"])
    assert "nothing to do" in capsys.readouterr().out
    out.rename(progress)  # a run stopped before its end leaves only the progress file
    _train(args + ["--steps", "3"])
    assert f"resumed {progress} at step 2" in capsys.readouterr().out
    assert torch.load(out, weights_only=True)["step"] == 3 and not progress.exists()
    assert "optimizer" not in torch.load(out, weights_only=True)
    _train(args + ["--steps", "4"])  # more steps continue from the trained net
    assert "AdamW starts afresh" in capsys.readouterr().out
    assert torch.load(out, weights_only=True)["step"] == 4
    assert table.read_text().count("mIoU") == 3
    quality = read_quality(out)  # written beside the checkpoint, for the study
    assert quality["miou"] == torch.load(out, weights_only=True)["manifest"]["val_miou"]
    assert quality["title"].startswith("det.pt: lraspp_mobilenet_v3_large trained on domain B")
    out.with_name("det.pt.quality.json").unlink()  # measured again, by the quality recipe
    dq.main(["--checkpoint", str(out), "--val-frames", "4", "--width", "32", "--height",
             "24", "--cache", str(cache), "--table", str(table)])
    assert read_quality(out)["miou"] == quality["miou"]
    assert "learned backend, trained on domain B, evaluated on 4" in read_quality(out)["title"]
    assert table.read_text().count("mIoU") == 4


def _train(args: list[str]) -> None:
    threads = torch.get_num_threads()  # the recipe sets its own; give conftest's back
    try:
        td.main(args)
    finally:
        torch.set_num_threads(threads)


def test_maskrcnn_fine_tunes_from_a_coco_checkpoint(tmp_path, capsys):
    cache = tmp_path / "cache"
    _fake_cache(cache, "train", "A", 4, 0)
    _fake_cache(cache, "val", "A", 2, 1)
    torch.manual_seed(0)
    coco = maskrcnn_resnet50_fpn(weights=None, weights_backbone=None, num_classes=91)
    init = tmp_path / "coco.pt"
    torch.save(coco.state_dict(), init)
    out = tmp_path / "maskrcnn.pt"
    _train(["--architecture", "maskrcnn_resnet50_fpn", "--init", str(init), "--out", str(out),
            "--frames", "4", "--val-frames", "2", "--width", "32", "--height", "24",
            "--batch", "2", "--steps", "1", "--lr", "1e-3", "--cache", str(cache)])
    assert "init: " in capsys.readouterr().out
    ckpt = torch.load(out, weights_only=True)
    assert ckpt["manifest"]["architecture"] == "maskrcnn_resnet50_fpn"
    assert ckpt["manifest"]["categories"] == FINETUNED_LABELS
    state, start = ckpt["model"], coco.state_dict()
    assert state["roi_heads.box_predictor.cls_score.weight"].shape[0] == 16
    # frozen stem kept, trained stage 4 moved, class heads fresh
    assert torch.equal(state["backbone.body.conv1.weight"], start["backbone.body.conv1.weight"])
    assert not torch.equal(state["backbone.body.layer4.0.conv1.weight"],
                           start["backbone.body.layer4.0.conv1.weight"])
    det = Detect("maskrcnn", checkpoint=out, min_size=24, max_size=32)
    with torch.no_grad():
        sem = det.detector(torch.zeros(1, 24, 32, 3, dtype=torch.uint8))
    assert sem.shape == (1, 24, 32)


def test_maskrcnn_refuses_another_architecture_and_empty_init(tmp_path):
    cache = tmp_path / "cache"
    _fake_cache(cache, "train", "B", 8, 0)
    _fake_cache(cache, "val", "A", 4, 1)
    seg = tmp_path / "seg.pt"
    _train(["--domain", "B", "--out", str(seg), "--frames", "8", "--val-frames", "4",
            "--width", "32", "--height", "24", "--batch", "2", "--steps", "1",
            "--cache", str(cache)])
    with pytest.raises(ValueError, match="architecture='lraspp_mobilenet_v3_large'"):
        Detect("maskrcnn", checkpoint=seg)
    bad = tmp_path / "bad.pt"
    torch.save({"unrelated.weight": torch.zeros(3)}, bad)
    with pytest.raises(ValueError, match="init="):
        _train(["--architecture", "maskrcnn_resnet50_fpn", "--init", str(bad), "--out",
                str(tmp_path / "m.pt"), "--frames", "8", "--val-frames", "4", "--width",
                "32", "--height", "24", "--steps", "1", "--cache", str(cache)])
