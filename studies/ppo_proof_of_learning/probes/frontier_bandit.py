"""Which PPO step sizes learn a frontier preference at a training run's signal to noise.

    python studies/ppo_proof_of_learning/probes/frontier_bandit.py
    # table + results/frontier_bandit.txt; --updates 5 --gap 1 --noise 0: a quick look

Trains the frontier head (SemExp's CNN, 160 samples per update, 4 epochs x minibatch 32,
raw advantages) on the synthetic bandit of ``tests/_frontier_bandit.py``: reward ``--gap``
for the largest valid slot plus noise of sd ``--noise``. Under uniform choice the largest
of a training goal step's frontiers earns about 0.05-0.19 more reward per goal step than
the mean or the smallest choice, against a per-step spread of about 0.8
(frontier_signal.txt), so the default gap 0.1 over noise 0.8 stands for that signal. Each
row is one learning rate and schedule; the columns give the right slot's probability
every ``--every`` updates.
"""

from __future__ import annotations

import argparse

import torch
from study import RESULTS, machine, write_report  # isort: split

from _frontier_bandit import bandit_curve
from tqdm import tqdm

from torchnav.policy.ppo_update import PPOSettings

SETTINGS = ((7e-4, "linear"), (7e-4, "constant"), (2.5e-3, "linear"), (2.5e-3, "constant"))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--gap", type=float, default=0.1)
    ap.add_argument("--noise", type=float, default=0.8)
    ap.add_argument("--updates", type=int, default=50)
    ap.add_argument("--every", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    torch.set_num_threads(2)
    rows = []
    for lr, schedule in tqdm(SETTINGS, desc="settings"):
        settings = PPOSettings(lr=lr, lr_schedule=schedule, normalize_advantage=False)
        curve = bandit_curve(settings, args.gap, args.noise, args.updates,
                             every=args.every, seed=args.seed)
        rows.append([f"{lr:g}", schedule] + [f"{p:.3f}" for p in curve])
    header = ["lr", "schedule"] + [f"p(right), update {i * args.every}"
                                   for i in range(len(rows[0]) - 2)]
    title = (f"Frontier bandit, gap {args.gap} over noise sd {args.noise}, 160 samples per "
             f"update, seed {args.seed}, {machine()}")
    print(write_report(RESULTS / "frontier_bandit.txt", title, header, rows))


if __name__ == "__main__":
    main()
