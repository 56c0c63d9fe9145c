"""Run an oracle episode on val_mini with the gt detector; write the final map next to
the ground-truth top-down plan and a video of frames beside the growing map.

    python recipes/show_map.py --episode 0 --out outputs/map
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from torchrl.envs import Compose, TransformedEnv

from torchnav import keys
from torchnav.eval.map_quality import obstacle_iou, true_obstacles
from torchnav.nav.oracle import GeodesicOracle
from torchnav.perception.detect import Detect
from torchnav.perception.semantic_map import EXPLORED, OBSTACLE, SemanticMap
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.render_rgbd import RenderRGBD
from torchnav.viz.house_picture import save_png, side_by_side, topdown
from torchnav.viz.map_picture import frames_and_map, map_image, write_video


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episode", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("outputs/map"))
    ap.add_argument("--video-frames", type=int, default=60)
    args = ap.parse_args()
    src = EpisodeSource("val_mini")
    src.start_at(args.episode)
    base = ObjectNavEnv("val_mini", num_envs=1, source=src)
    sm = SemanticMap()
    env = TransformedEnv(base, Compose(RenderRGBD(), Detect("gt"), sm))
    oracle = GeodesicOracle(base)
    td = env.reset()
    video = [frames_and_map(td[keys.RGB][0].numpy(), td[keys.SEMANTIC][0].numpy(),
                            td[keys.LOCAL_MAP][0])]
    while not bool(td["done"].any()):
        td = env.step(oracle(td))["next"]
        if len(video) < args.video_frames:
            video.append(frames_and_map(td[keys.RGB][0].numpy(), td[keys.SEMANTIC][0].numpy(),
                                        td[keys.LOCAL_MAP][0]))
    ep = base.episodes[0]
    data = base.store.scene(ep.scene_id)
    grid = data.grid
    # the global map sampled at the plan's cell centres, so both pictures line up
    g, origin = sm.glob[0], sm.origin[0].numpy()
    gy, gx = grid.shape
    cols = np.floor((grid.origin[0] + (np.arange(gx) + 0.5) * grid.resolution - origin[0])
                    / sm.res).astype(int).clip(0, g.shape[-1] - 1)
    rows = np.floor((grid.origin[1] + (np.arange(gy) + 0.5) * grid.resolution - origin[1])
                    / sm.res).astype(int).clip(0, g.shape[-2] - 1)
    on_plan = g[:, torch.from_numpy(rows)[:, None], torch.from_numpy(cols)[None, :]]
    plan = topdown(data.house, grid, ep.floor_id, scale=2)
    args.out.mkdir(parents=True, exist_ok=True)
    save_png(args.out / "map_vs_gt.png", side_by_side(map_image(on_plan, scale=2), plan))
    clip = write_video(args.out / "episode.mp4", video)
    gn = g.numpy()
    iou = obstacle_iou(gn[OBSTACLE] > 0, true_obstacles(data.house, ep.floor_id, tuple(origin),
                                                         gn.shape[1:], sm.res), gn[EXPLORED] > 0)
    print(f"{ep.scene_id} episode {ep.episode_id}: {int(td[keys.EPISODE_STEPS][0])} steps, "
          f"obstacle IoU (1-cell tolerance) {iou:.3f}; wrote {args.out / 'map_vs_gt.png'}, "
          f"{clip}")


if __name__ == "__main__":
    main()
