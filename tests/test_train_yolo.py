"""recipes/train_yolo.py: one epoch through ultralytics' training API with the network
refused, a checkpoint the yolo backend loads with torchnav's categories, the quality
table, a rerun that reuses the finished checkpoint, and a killed run that resumes."""

import importlib.util
import socket
from pathlib import Path

import pytest
import torch

from torchnav.categories import CATEGORIES

pytest.importorskip("ultralytics")
pytest.importorskip("polars")  # ultralytics' trainer reads its results csv with it

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("train_yolo", ROOT / "recipes" / "train_yolo.py")
ty = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ty)


def _fake_cache(cache: Path, split: str, n: int, seed: int) -> None:
    """Noise frames, each with one tv (a bright box), in train_detector's cache format."""
    g = torch.Generator().manual_seed(seed)
    cache.mkdir(exist_ok=True)
    rgb = torch.randint(0, 256, (n, 24, 32, 3), dtype=torch.uint8, generator=g)
    sem = torch.full((n, 24, 32), 16, dtype=torch.uint8)
    inst = torch.zeros(n, 24, 32, dtype=torch.int32)
    rgb[:, 6:14, 8:20], sem[:, 6:14, 8:20], inst[:, 6:14, 8:20] = 250, 5, 1
    torch.save({"rgb": rgb, "semantic": sem, "instance": inst},
               cache / f"frames_{split}_A_{n}_32x24_s{seed}.pt")


def test_trains_offline_into_a_backend_checkpoint(tmp_path, monkeypatch, capsys):
    def refuse(*args, **kwargs):
        raise AssertionError(f"ultralytics reached for the network: {args}")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "getaddrinfo", refuse)
    cache = tmp_path / "cache"
    _fake_cache(cache, "train", 8, 0)
    _fake_cache(cache, "val", 4, 1)
    out, table = tmp_path / "yolo.pt", tmp_path / "quality.txt"
    args = ["--out", str(out), "--frames", "8", "--val-frames", "4", "--width", "32",
            "--height", "24", "--imgsz", "32", "--epochs", "1", "--batch", "4",
            "--cache", str(cache), "--table", str(table)]
    threads = torch.get_num_threads()
    try:
        ty.main(args)
        assert "trained in" in capsys.readouterr().out
        ty.main(args)  # finished: evaluated again, not retrained
        assert "trained in" not in capsys.readouterr().out
    finally:
        torch.set_num_threads(threads)
    from torchnav.perception.yolo_detector import YoloDetector

    detector = YoloDetector(out)
    assert detector.names == dict(enumerate(CATEGORIES))
    assert detector(torch.zeros(1, 24, 32, 3, dtype=torch.uint8)).shape == (1, 24, 32)
    assert table.read_text().count("mIoU") == 2
    from torchnav.perception.detector_quality import read_quality

    assert read_quality(out)["title"].startswith("yolo.pt: yolo11n-seg.yaml trained by")
    labels = (cache / "yolo_A8_A4_32x24_s0" / "labels" / "train" / "000000.txt").read_text()
    assert labels.startswith("5 ")  # the tv, as torchnav's category id
    from ultralytics import settings

    assert settings["sync"] is False and settings["raytune"] is False


def test_a_killed_run_resumes(tmp_path, monkeypatch, capsys):
    from ultralytics.engine.trainer import BaseTrainer

    cache = tmp_path / "cache"
    _fake_cache(cache, "train", 8, 0)
    _fake_cache(cache, "val", 4, 1)
    out = tmp_path / "yolo.pt"
    args = ["--out", str(out), "--frames", "8", "--val-frames", "4", "--width", "32",
            "--height", "24", "--imgsz", "32", "--epochs", "2", "--batch", "4",
            "--cache", str(cache)]
    save = BaseTrainer.save_model

    def killed_after_first_epoch(self):
        save(self)
        if self.epoch == 0:
            raise KeyboardInterrupt("killed")

    threads = torch.get_num_threads()
    try:
        monkeypatch.setattr(BaseTrainer, "save_model", killed_after_first_epoch)
        with pytest.raises(KeyboardInterrupt):
            ty.main(args)
        assert not out.exists()
        monkeypatch.setattr(BaseTrainer, "save_model", save)
        ty.main(args)
    finally:
        torch.set_num_threads(threads)
    assert "resuming" in capsys.readouterr().out
    assert torch.load(out, weights_only=False)["epoch"] == -1  # stripped: a finished run
    results = Path(f"{out}.run") / "train" / "results.csv"
    assert [row.split(",")[0] for row in results.read_text().splitlines()[1:]] == ["1", "2"]
