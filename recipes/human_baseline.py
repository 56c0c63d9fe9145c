"""Human expert baseline: serve the teleoperation page, or score the participants.

    # 1. a reference run on the full split (any agent; its SR fixes the subset)
    python recipes/evaluate.py eval=val out_dir=outputs/eval/reference
    # 2. serve the study (the subset is chosen once and stored in the results folder)
    python recipes/human_baseline.py serve --reference outputs/eval/reference/episodes.jsonl \\
        --subset-size 50 --results outputs/human --participants p01,p02,p03
    #    each participant opens http://127.0.0.1:8000, enters an id, reads the
    #    instructions, plays practice (at least --practice-min episodes), then the
    #    evaluation; a later `serve --results outputs/human` continues the same study
    #    (`--participants p04` there registers one more)
    # 3. the table (per participant and the mean), also written under the results folder
    python recipes/human_baseline.py score --results outputs/human

``--episodes 3,17,42`` or ``--all`` (with ``--split val_mini``, say) replace the
reference-based subset, e.g. for a pilot.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from pathlib import Path

import torch

from torchnav.human.app import HumanBaselineApp
from torchnav.human.protocol import Protocol, play_order
from torchnav.human.scoring import write_tables
from torchnav.human.selection import load_reference, select_subset, subset_success_rate
from torchnav.human.server import make_server
from torchnav.sim.episodes import load_split


def build_protocol(args: argparse.Namespace) -> Protocol:
    """The study's protocol: stored in the results folder, or chosen from the arguments."""
    stored = Path(args.results) / "protocol.json"
    chosen = args.reference or args.episodes or args.all
    if stored.exists() and not chosen:
        return Protocol.load(args.results)
    n = len(load_split(args.split).episodes)
    reference: dict = {}
    if args.episodes:
        subset = [int(x) for x in args.episodes.split(",")]
    elif args.all:
        subset = list(range(n))
    elif args.reference:
        success, scenes = load_reference(args.reference)
        if set(success) != set(range(n)):
            sys.exit(f"--reference {args.reference}: holds {len(success)} episodes, not all "
                     f"{n} of split {args.split!r}; finish the reference run first")
        try:
            subset = select_subset(success, args.subset_size, groups=scenes, seed=args.seed)
        except ValueError as e:
            sys.exit(f"--subset-size: {e}")
        reference = {"path": str(args.reference), "size": args.subset_size, "seed": args.seed,
                     "sr_split": sum(success.values()) / n,
                     "sr_subset": subset_success_rate(success, subset)}
    else:
        sys.exit("choose the evaluation episodes: --reference RUN/episodes.jsonl (the study's "
                 "protocol), --episodes i,j,k or --all")
    return Protocol(split=args.split, episodes=play_order(subset, args.seed),
                    practice_split=args.practice_split,
                    practice_episodes=args.practice_episodes,
                    practice_min=args.practice_min, practice_seed=args.seed,
                    width=args.width, height=args.height, max_steps=args.max_steps,
                    reference=reference)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    serve = sub.add_parser("serve", help="serve the teleoperation page")
    score = sub.add_parser("score", help="write and print the participants' table")
    for q in (serve, score):
        q.add_argument("--results", default="outputs/human", help="results folder")
    serve.add_argument("--split", default="val")
    serve.add_argument("--reference", help="episodes.jsonl of a reference run on --split")
    serve.add_argument("--subset-size", type=int, default=50)
    serve.add_argument("--episodes", help="comma-separated split indices instead")
    serve.add_argument("--all", action="store_true", help="every episode of --split")
    serve.add_argument("--seed", type=int, default=0)
    serve.add_argument("--practice-split", default="train")
    serve.add_argument("--practice-episodes", type=int, default=5,
                       help="practice episodes offered")
    serve.add_argument("--practice-min", type=int, default=3,
                       help="practice episodes required before the evaluation")
    serve.add_argument("--participants",
                       help="comma-separated ids to register; once any are, the evaluation "
                            "refuses other ids")
    serve.add_argument("--width", type=int, default=160)
    serve.add_argument("--height", type=int, default=120)
    serve.add_argument("--max-steps", type=int, default=500)
    serve.add_argument("--host", default="127.0.0.1")
    serve.add_argument("--port", type=int, default=8000)
    serve.add_argument("--allowed-host", action="append", default=[],
                       help="another host name the page is opened by (e.g. behind a proxy)")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    if args.command == "score":
        try:
            print(write_tables(args.results))
        except ValueError as e:  # no study here, a damaged protocol or record
            print(f"score: {e}", file=sys.stderr)
            sys.exit(2)
        return
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    try:
        protocol = build_protocol(args)
        ids = args.participants.split(",") if args.participants is not None else None
        app = HumanBaselineApp(args.results, protocol, participants=ids)
    except ValueError as e:  # another study here, a bad subset, id or protocol
        sys.exit(str(e))
    ref = protocol.reference
    if ref:
        print(f"evaluation subset: {len(protocol.episodes)} of split {protocol.split!r}; "
              f"reference SR {ref['sr_subset']:.3f} on it, {ref['sr_split']:.3f} on the split")
    server = make_server(app, args.host, args.port, hosts=args.allowed_host)
    registered = "any id" if app.registered is None else f"{len(app.registered)} registered ids"
    print(f"serving on http://{server.address}/  (results in {app.root}; evaluation open to "
          f"{registered} after {protocol.practice_min} practice episodes; Ctrl-C to stop)")
    def stop(*_):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)  # `kill` ends the study like Ctrl-C: tables written
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
        try:
            print(write_tables(args.results))
        except ValueError as e:
            print(f"score: {e}", file=sys.stderr)


if __name__ == "__main__":
    main()
