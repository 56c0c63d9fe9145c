"""recipes/calibrate_noise.py: a trained detector's measured rates as a noisy config."""

import importlib.util
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

from torchnav.categories import BACKGROUND
from torchnav.perception.learned_detector import build_network, make_manifest, save_checkpoint
from torchnav.perception.noisy_detector import NoisyDetector

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("calibrate_noise",
                                               ROOT / "recipes" / "calibrate_noise.py")
cn = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cn)
ARCH = "lraspp_mobilenet_v3_large"


def test_writes_a_noisy_config_of_the_measured_rates(tmp_path, capsys):
    cache = tmp_path / "cache"
    cache.mkdir()
    sem = torch.full((6, 24, 32), BACKGROUND, dtype=torch.uint8)
    inst = torch.zeros(6, 24, 32, dtype=torch.int32)
    sem[:, 4:12, 4:12], inst[:, 4:12, 4:12] = 3, 1  # a bed in every frame
    rgb = torch.randint(0, 256, (6, 24, 32, 3), dtype=torch.uint8)
    torch.save({"rgb": rgb, "semantic": sem, "instance": inst},
               cache / "frames_val_A_6_32x24_s1.pt")
    ckpt = tmp_path / "det.pt"
    save_checkpoint(ckpt, build_network(ARCH), make_manifest(ARCH, (24, 32), "A", 0.1))
    out, table = tmp_path / "noisy_like.yaml", tmp_path / "rates.txt"
    cn.main(["--checkpoint", str(ckpt), "--out", str(out), "--frames", "6", "--width", "32",
             "--height", "24", "--cache", str(cache), "--table", str(table)])
    cfg = OmegaConf.load(out)
    assert cfg.name == "noisy" and "sha256" in out.read_text().splitlines()[1]
    noise = OmegaConf.to_container(cfg.options.noise)
    pred = cn.predictions("learned", str(ckpt), rgb)
    bed_seen = float(((pred[:, 4:12, 4:12] < 15).flatten(1).float().mean(1) >= 0.5).float().mean())
    assert dict(map(tuple, noise["category_miss_rate"]))["bed"] == round(1 - bed_seen, 4)
    NoisyDetector(noise)  # the config builds the detector it names
    assert "bed" in table.read_text() and "wrote" in capsys.readouterr().out
    blank = tmp_path / "sure.yaml"  # threshold 1: no pixel is that sure, the bed is missed
    cn.main(["--checkpoint", str(ckpt), "--out", str(blank), "--frames", "6", "--width", "32",
             "--height", "24", "--cache", str(cache), "--score-threshold", "1.0"])
    assert "score_threshold 1.0" in blank.read_text().splitlines()[1]
    sure = OmegaConf.to_container(OmegaConf.load(blank).options.noise)
    assert dict(map(tuple, sure["category_miss_rate"]))["bed"] == 1.0
    with pytest.raises(SystemExit, match="must be a .yaml"):
        cn.main(["--checkpoint", str(ckpt), "--out", str(tmp_path / "x.txt")])
