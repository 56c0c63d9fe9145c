"""What the std of SemExp's sigmoid-Gaussian goal earns, and how much of it a policy
gradient sees.

    python studies/ppo_proof_of_learning/probes/std_signal.py
    # table + results/std_signal.txt; --steps 4 --envs 2 --stds 1: a quick look

Runs the PPO training env of run 8 (``RUN_ENVS[8]`` of ``study.py``, the env of the
former ``proof_of_learning_sigmoid_gaussian``: 64 train houses, reward type 2, no
test-time strategies, gt detector) with goals ``sigmoid(z)``, ``z ~ N(0, s^2)`` per
local-map coordinate, for each ``s`` of ``--stds``: the untrained policy's rule at
``s = 1``, with its state-dependent mean left at 0. For every goal step it records the m^2 the
step explored, whether it succeeded, its rewards and ``e = z / s``. Reported per ``s``:
m^2, success and both reward types per goal step; m^2 of a goal step by how far its own
goal lies out (``|e|^2``, both coordinates), which is what a one-step credit can see; and
the per-sample signal-to-noise ratio of the policy gradient on ``log s``, mean / sd of
``A * (|e|^2 - 2)`` with ``A`` the discounted return (type 1, type 2, explored area
alone) standardised over all steps, at ``gamma`` 0 and 0.99 (no baseline: a critic
removes the share of the noise it predicts). PPO moves a state-independent parameter like
``log s`` by about its learning rate per Adam step only while this gradient keeps its
sign, so a ratio near 0 means ``s`` drifts however much a larger ``s`` would pay.
"""

from __future__ import annotations

import argparse
from itertools import pairwise

import torch
from goal_step_rollout import discounted_returns, goal_step_rows
from study import RESULTS, RUN_ENVS, machine, report_text
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.rewards import ObjectNavReward

REWARDS = {"type1": ObjectNavReward("type1"), "type2": ObjectNavReward("type2"),
           "area": ObjectNavReward("type2", success=0.0, step_penalty=0.0)}
E2_BINS = (0.0, 0.5, 1.0, 2.0, 4.0, float("inf"))


def std_steps(s: float, envs: int, steps: int, seed: int) -> torch.Tensor:
    """Return (steps, envs, 7) rows: |e|^2, m^2 explored, success, done and the type 1,
    type 2 and area-only rewards of each goal step with goals sigmoid(N(0, s^2))."""
    def act(td: TensorDictBase, gen: torch.Generator) -> TensorDictBase:
        e = torch.randn(envs, 2, generator=gen)
        return td.set("e", e).set(keys.GOAL, torch.sigmoid(s * e))

    def row(td: TensorDictBase, nxt: TensorDictBase) -> torch.Tensor:
        return torch.stack([td["e"].square().sum(1),
                            nxt[keys.EXPLORED_AREA] - td[keys.EXPLORED_AREA],
                            nxt[keys.SUCCESS].float(), nxt["done"][:, 0].float()]
                           + [r.reward(td, nxt) for r in REWARDS.values()], 1)

    return goal_step_rows(RUN_ENVS[8], envs, steps, seed, act, row, f"s = {s:g}")


def gradient_snr(e2: torch.Tensor, ret: torch.Tensor) -> float:
    """Return mean / sd over samples of the score-function estimate of d J / d log s:
    the standardised return times d log N(z; 0, s^2) / d log s = |e|^2 - 2 (2-D)."""
    g = (ret - ret.mean()) / ret.std() * (e2 - 2)
    return float(g.mean() / g.std())


def std_row(s: float, r: torch.Tensor, tail: int) -> list:
    """Return one table row of the rows ``r`` of std ``s`` (see :func:`std_steps`); the
    last ``tail`` steps of each env only feed the returns of earlier steps."""
    e2, area, success, done = r[..., 0], r[..., 1], r[..., 2], r[..., 3]
    by_e2 = [area[(e2 >= lo) & (e2 < hi)].mean() for lo, hi in pairwise(E2_BINS)]
    snr = [gradient_snr(e2[:-tail], discounted_returns(r[..., 4 + i], done, g)[:-tail])
           for i in range(len(REWARDS)) for g in (0.0, 0.99)]
    return [f"{s:g}", e2.numel(), f"{area.mean():.2f}", f"{100 * success.mean():.1f}",
            f"{r[..., 4].mean():.3f}", f"{r[..., 5].mean():.3f}",
            " ".join(f"{a:.1f}" for a in by_e2), " ".join(f"{x:+.3f}" for x in snr),
            f"{e2[:-tail].numel() ** -0.5:.3f}"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--stds", type=float, nargs="+", default=[1.0, 3.0])
    args = ap.parse_args()
    if any(s <= 0 for s in args.stds):
        ap.error(f"--stds={args.stds}: each must be > 0")
    tail = min(20, args.steps - 1)
    rows = [std_row(s, std_steps(s, args.envs, args.steps, args.seed), tail)
            for s in args.stds]
    header = ["s", "goal steps", "m^2 per step", "successes per 100 steps",
              "type 1 per step", "type 2 per step",
              "m^2 by own |e|^2 in [0, .5) [.5, 1) [1, 2) [2, 4) [4, inf)",
              "gradient SNR on log s, type 1 / type 2 / area at gamma 0 0.99",
              "SNR standard error"]
    text = report_text(f"Sigmoid-Gaussian std and its policy-gradient signal, {machine()}, "
                       f"{args.envs} envs x {args.steps} goal steps, seed {args.seed}",
                       header, rows)
    (RESULTS / "std_signal.txt").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
