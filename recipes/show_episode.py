"""Write a PNG: the top-down house (rooms, objects, success region, start, oracle path)
beside a strip of RGB, depth and semantic frames along the oracle's episode.

    python recipes/show_episode.py --split val_mini --episode 0 --out episode.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

from torchnav.viz.episode_picture import episode_picture
from torchnav.viz.house_picture import save_png


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", default="val_mini")
    ap.add_argument("--episode", type=int, default=0)
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--out", type=Path, default=Path("episode.png"))
    args = ap.parse_args()
    save_png(args.out, episode_picture(args.split, args.episode, args.width))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
