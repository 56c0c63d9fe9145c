"""Print (or write) one metrics table from the summaries of evaluation runs.

    python recipes/results_table.py outputs/eval/val_mini-frontier-gt-m240-all \
        outputs/eval/val_mini-corner-gt-m240-all [--out table.md]

Each argument is an ``out_dir`` of ``recipes/evaluate.py``; its ``summary.json`` is one
row (SR, SPL, DTS, D-SR, D-SPL, D-DTS with 95 % intervals), in the order given.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from torchnav.eval.summary import results_table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, help="evaluation out_dirs")
    parser.add_argument("--out", type=Path, help="also write the table to this file")
    args = parser.parse_args()
    try:
        table = results_table(args.runs)
    except FileNotFoundError as e:
        raise SystemExit(str(e)) from None
    print(table)
    if args.out:
        args.out.write_text(table + "\n")


if __name__ == "__main__":
    main()
