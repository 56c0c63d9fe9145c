"""recipes/train_detector.py: frames of the asked domain, checkpoint manifest, resume."""

import importlib.util
from pathlib import Path

import torch

from torchnav.categories import BACKGROUND
from torchnav.perception.learned_detector import LABELS
from torchnav.sim.camera import Camera

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("train_detector",
                                               ROOT / "recipes" / "train_detector.py")
td = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(td)


def test_render_frames_shapes():
    frames = td.render_frames("train", "B", 3, Camera(16, 12), seed=0, num_envs=1, walk=3)
    assert frames["rgb"].shape == (3, 12, 16, 3) and frames["semantic"].shape == (3, 12, 16)
    assert int(frames["semantic"].max()) <= BACKGROUND


def test_class_weights_favour_rare_labels():
    sem = torch.full((1, 10, 10), BACKGROUND)
    sem[0, 0, :2] = 0
    w = td.class_weights(sem)
    assert w.shape == (len(LABELS),) and w[0] > w[BACKGROUND] and w[5] == 1.0


def _fake_cache(cache: Path, split: str, domain: str, n: int, seed: int) -> None:
    g = torch.Generator().manual_seed(seed)
    cache.mkdir(exist_ok=True)
    torch.save({"rgb": torch.randint(0, 256, (n, 24, 32, 3), dtype=torch.uint8, generator=g),
                "semantic": torch.randint(0, 17, (n, 24, 32), dtype=torch.uint8, generator=g)},
               cache / f"frames_{split}_{domain}_{n}_32x24_s{seed}.pt")


def test_train_writes_manifest_and_resumes(tmp_path, capsys):
    cache = tmp_path / "cache"
    _fake_cache(cache, "train", "B", 8, 0)
    _fake_cache(cache, "val", "A", 4, 1)
    out, table = tmp_path / "det.pt", tmp_path / "quality.txt"
    args = ["--domain", "B", "--out", str(out), "--frames", "8", "--val-frames", "4",
            "--width", "32", "--height", "24", "--batch", "2", "--ckpt-every", "1",
            "--cache", str(cache), "--table", str(table)]
    threads = torch.get_num_threads()  # the recipe sets its own; give conftest's back
    try:
        td.main(args + ["--steps", "2"])
        ckpt = torch.load(out, weights_only=True)
        assert ckpt["step"] == 2 and ckpt["manifest"]["appearance_domain"] == "B"
        assert ckpt["manifest"]["input_size"] == [24, 32]
        assert 0.0 <= ckpt["manifest"]["val_miou"] <= 1.0
        td.main(args + ["--steps", "3"])
    finally:
        torch.set_num_threads(threads)
    assert "resumed" in capsys.readouterr().out
    assert torch.load(out, weights_only=True)["step"] == 3
    assert table.read_text().count("mIoU") == 2
