"""Frames to train and score detectors on: random walks in a split's houses, rendered in
an appearance domain, cached on disk.

``render_frames`` walks ``ObjectNavEnv`` envs at random (forward half the time) in a
split's houses re-skinned in appearance ``domain`` (a scene id's last field:
``tn2-s000001-f1-B`` is train house 1 in domain B) and keeps every frame's RGB, semantic
and instance ground truth; ``cached_frames`` renders once per (split, domain, count,
size, seed) and reloads the file afterwards.

>>> from torchnav.sim.camera import Camera
>>> f = render_frames("val_mini", "B", 4, Camera(32, 24), seed=0, num_envs=2, walk=2)
>>> f["rgb"].shape, f["semantic"].dtype, f["instance"].dtype
(torch.Size([4, 24, 32, 3]), torch.uint8, torch.int32)
"""

from __future__ import annotations

import os
from pathlib import Path

import torch
from torchrl.envs import TransformedEnv
from tqdm import tqdm

from torchnav import keys
from torchnav.sim.camera import Camera
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.render_rgbd import RenderRGBD


def render_frames(split: str, domain: str, n: int, camera: Camera, seed: int,
                  num_envs: int = 8, walk: int = 12) -> dict[str, torch.Tensor]:
    """Return ``n`` frames (``rgb``, ``semantic``, ``instance`` ground truth) of random
    walks in ``split``'s houses re-skinned in appearance ``domain``; every env restarts
    after ``walk`` steps."""
    src = EpisodeSource(split, seed=seed, sample=True)
    src.scenes = [s.rsplit("-", 1)[0] + f"-{domain}" for s in src.scenes]
    env = TransformedEnv(ObjectNavEnv(num_envs=num_envs, source=src, seed=seed),
                         RenderRGBD(camera))
    g = torch.Generator().manual_seed(seed)
    rgb, sem, inst = [], [], []
    with tqdm(total=n, desc=f"render {split}/{domain}") as bar:
        while sum(len(r) for r in rgb) < n:
            td = env.reset()
            for _ in range(walk):
                action = torch.multinomial(torch.tensor([0.0, 0.5, 0.25, 0.25]), num_envs,
                                           replacement=True, generator=g)
                td = env.step(td.set(keys.ACTION, action))["next"]
                rgb.append(td[keys.RGB])
                sem.append(td[keys.SEMANTIC_GT].to(torch.uint8))
                inst.append(td[keys.INSTANCE_GT].to(torch.int32))
                bar.update(num_envs)
    return {"rgb": torch.cat(rgb)[:n], "semantic": torch.cat(sem)[:n],
            "instance": torch.cat(inst)[:n]}


def cached_frames(cache: Path, split: str, domain: str, n: int, camera: Camera,
                  seed: int) -> dict[str, torch.Tensor]:
    """Return :func:`render_frames`' frames, rendered once into ``cache`` and reloaded."""
    path = cache / f"frames_{split}_{domain}_{n}_{camera.width}x{camera.height}_s{seed}.pt"
    if path.exists():
        return torch.load(path, weights_only=True)
    frames = render_frames(split, domain, n, camera, seed)
    cache.mkdir(parents=True, exist_ok=True)
    tmp = Path(f"{path}.{os.getpid()}.tmp")  # concurrent runs may render the same frames
    torch.save(frames, tmp)
    tmp.replace(path)
    return frames
