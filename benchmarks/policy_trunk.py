"""The policy trunk as built against its earlier forward, and each change alone.

    python benchmarks/policy_trunk.py            # 1 thread, 5 interleaved rounds

``MapEncoder`` (the actor-critic trunk: 2x max-pool, backbone, embeddings, MLP) on
maps of the study's size (M = 240; the compressed observation, 3 uint8 channels, and
the standard one, 24 float channels), one PPO minibatch (32) forward and backward and
one collection batch (8) forward without gradients, for ResNet-18 and SemExp's CNN.
Three variants with the same weights, call by call: ``before`` (the forward before
2026-12-25: scale to float, ``max_pool2d``, contiguous layout), ``pooled`` (the sliced
maximum of ``max_pooled`` on the raw map, contiguous layout) and the trunk as built
(``max_pooled`` and channels-last convolutions). Prints the median ms of each, the
speed-ups over ``before`` and the largest feature difference, and appends to
``benchmarks/results/policy_trunk.txt``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import torch
import torch.nn.functional as F

sys.path.insert(0, str(Path(__file__).parent))
from ab_trees import append_table  # noqa: E402
from interleaved_calls import median_ms  # noqa: E402

from torchnav.policy.map_encoder import MapEncoder  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "policy_trunk.txt"


def contiguous_twin(enc: MapEncoder, network: str) -> MapEncoder:
    """Return a copy of ``enc`` (a ``network`` trunk) with its weights, contiguous."""
    twin = MapEncoder(network, enc.in_channels, enc.map_size, enc.pool)
    twin.load_state_dict(enc.state_dict())
    twin.memory_format = torch.contiguous_format
    return twin


def before(enc: MapEncoder, obs: torch.Tensor, orientation: torch.Tensor,
           goal: torch.Tensor) -> torch.Tensor:
    """The trunk's forward before 2026-12-25 (for a contiguous-layout ``enc``)."""
    x = obs.float() / 255.0 if obs.dtype == torch.uint8 else obs.float()
    x = F.max_pool2d(x, enc.pool)
    feats = torch.cat([enc.backbone(x), enc.orientation(orientation), enc.goal(goal)], -1)
    return enc.mlp(feats)


def inputs(batch: int, channels: int) -> tuple[torch.Tensor, ...]:
    """Return maps (uint8 for 3 channels, 0/1 float for 24), orientations and goals."""
    g = torch.Generator().manual_seed(1)
    if channels == 3:
        maps = torch.randint(0, 256, (batch, 3, 240, 240), generator=g, dtype=torch.uint8)
    else:
        maps = (torch.rand(batch, channels, 240, 240, generator=g) > 0.8).float()
    return (maps, torch.randint(0, 72, (batch,), generator=g),
            torch.randint(0, 6, (batch,), generator=g))


def update(forward, args) -> torch.Tensor:
    out = forward(*args)
    out.square().mean().backward()
    return out.detach()


def collect(forward, args) -> torch.Tensor:
    with torch.no_grad():
        return forward(*args)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    lines = [f"# policy trunk against its forward before 2026-12-25 "
             f"({time.strftime('%Y-%m-%d %H:%M')}, {os.uname().machine}, {args.threads} "
             f"thread(s), torch {torch.__version__}, M = 240, pool 2; median ms of "
             f"{args.rounds} interleaved calls)", "",
             "| network | obs channels | call | before ms | pooled ms | as built ms | "
             "pooled speed-up | as built speed-up | max feature diff |",
             "|---|---|---|---|---|---|---|---|---|"]
    for network in ("semexp", "resnet18"):
        for channels in (3, 24):
            torch.manual_seed(0)
            ours = MapEncoder(network, in_channels=channels, map_size=240, pool=2)
            old = contiguous_twin(ours, network)
            variants = {"before": lambda *a, old=old: before(old, *a), "pooled": old,
                        "as built": ours}
            for call, fn, batch in (("update (32, fwd + bwd)", update, 32),
                                    ("collect (8, fwd)", collect, 8)):
                x = inputs(batch, channels)
                ref = fn(variants["before"], x)
                diff = max(float((fn(f, x) - ref).abs().max()) for f in variants.values())
                ms = median_ms({k: lambda f=f, fn=fn, x=x: fn(f, x) for k, f in variants.items()},
                               args.rounds)
                lines.append(f"| {network} | {channels} | {call} | {ms['before']:.0f} | "
                             f"{ms['pooled']:.0f} | {ms['as built']:.0f} | "
                             f"{ms['before'] / ms['pooled']:.2f}x | "
                             f"{ms['before'] / ms['as built']:.2f}x | {diff:.1e} |")
                print(lines[-1], flush=True)
    print(append_table(RESULTS, lines))


if __name__ == "__main__":
    main()
