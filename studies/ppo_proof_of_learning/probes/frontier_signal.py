"""What a frontier slot earns in its goal step, by the kind of frontier chosen.

    python studies/ppo_proof_of_learning/probes/frontier_signal.py
    # table + results/frontier_signal.txt; --steps 4 --envs 2: a quick look

Runs the PPO training env of the train_ppo config the hydra ``overrides`` name (default
run 12's, ``RUN_ENVS[12]`` of ``study.py``: the 8 largest frontier clusters, reward type
2, no test-time strategies, 64 train houses) with a uniformly random valid slot every
goal step. Each goal step's chosen frontier is ranked among that step's valid ones by
distance and by size; per group (the nearest, farthest, largest or smallest of two or
more; the one valid frontier; all goal steps): m^2 explored, successes and reward per
goal step, and the gap of the mean discounted return (``gamma`` 0.99) against all goal
steps in units of the return's spread: the signal a policy that scores frontiers by their
features has to learn from. ``--policy NAME=PATH`` (repeatable) also reports, over the
same goal steps with at least two valid slots, the mean probability a frontier policy
gives each of the four kinds, against uniform choice's.

    python studies/ppo_proof_of_learning/probes/frontier_signal.py \
        --policy after=outputs/train/<run>/policy.pt
"""

from __future__ import annotations

import argparse

import torch
from goal_step_rollout import discounted_returns, goal_step_rows, policies_from_args
from study import RESULTS, RUN_ENVS, machine, report_text
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.perception.map_observation import MapObservation
from torchnav.policy.actor_critic import ActorCritic

GROUPS = ("nearest", "farthest", "largest", "smallest")


def frontier_steps(overrides: list[str], envs: int, steps: int, seed: int,
                   policies: dict[str, ActorCritic]) -> torch.Tensor:
    """Return (steps, envs, 8 + 4 P) rows of uniformly random valid frontier slots: valid
    slots, distance rank and size rank of the chosen one among them (0 = nearest /
    largest), its distance (m), m^2 explored, success, reward, done; then per policy its
    probabilities of the nearest, farthest, largest and smallest valid frontier."""
    views = {n: MapObservation(ac.spec.obs) for n, ac in policies.items()}  # each its own map

    def act(td: TensorDictBase, gen: torch.Generator) -> TensorDictBase:
        mask = td[keys.FRONTIER_MASK].float()
        return td.set(keys.GOAL_INDEX, torch.multinomial(mask, 1, generator=gen)[:, 0])

    def row(td: TensorDictBase, nxt: TensorDictBase) -> torch.Tensor:
        mask, f = td[keys.FRONTIER_MASK], td[keys.FRONTIER_FEATURES]
        i = td[keys.GOAL_INDEX][:, None]
        dist = f[..., 3].masked_fill(~mask, float("inf"))
        size = f[..., 2].masked_fill(~mask, -float("inf"))
        d_rank = (dist < dist.gather(1, i)).sum(1)
        s_rank = (size > size.gather(1, i)).sum(1)
        kinds = torch.stack([dist.argmin(1), dist.masked_fill(~mask, -1.0).argmax(1),
                             size.argmax(1), size.masked_fill(~mask, float("inf")).argmin(1)], 1)
        probs = []
        with torch.no_grad():
            for n, ac in policies.items():
                logits = ac.act(views[n](td.clone()))["logits"].masked_fill(~mask, -float("inf"))
                probs.append(logits.softmax(-1).gather(1, kinds))
        return torch.cat([torch.stack([mask.sum(1).float(), d_rank.float(), s_rank.float(),
                            10 * dist.gather(1, i)[:, 0],
                            nxt[keys.EXPLORED_AREA] - td[keys.EXPLORED_AREA],
                            nxt[keys.SUCCESS].float(), nxt["reward"][:, 0],
                            nxt["done"][:, 0].float()], 1), *probs], 1)

    return goal_step_rows(overrides, envs, steps, seed, act, row, "frontier slots")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("overrides", nargs="*", help="train_ppo overrides (default: run 12's)")
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--gamma", type=float, default=0.99)
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=PATH")
    args = ap.parse_args()
    policies = policies_from_args(ap, args.policy)
    bad = {n: ac.spec.action for n, ac in policies.items() if ac.spec.action != "frontier"}
    if bad:
        ap.error(f"--policy {bad}: action must be 'frontier'")
    name = " ".join(args.overrides) or "run 12 (proof_of_learning_frontier)"
    r = frontier_steps(args.overrides or RUN_ENVS[12], args.envs, args.steps, args.seed,
                       policies)
    tail = min(15, args.steps - 1)
    ret = discounted_returns(r[..., 6], r[..., 7], args.gamma)[:-tail]
    r = r[:-tail]
    many = r[..., 0] >= 2
    groups = {"nearest": many & (r[..., 1] == 0), "farthest": many & (r[..., 1] == r[..., 0] - 1),
              "largest": many & (r[..., 2] == 0), "smallest": many & (r[..., 2] == r[..., 0] - 1),
              "one frontier only": ~many, "all": torch.ones_like(many)}
    rows = [[g, int(m.sum()), f"{r[..., 3][m].mean():.2f}", f"{r[..., 4][m].mean():.2f}",
             f"{100 * r[..., 5][m].mean():.1f}", f"{r[..., 6][m].mean():.3f}",
             f"{(ret[m].mean() - ret.mean()) / ret.std():+.3f}"] for g, m in groups.items()]
    title = (f"Frontier slots of {name} under uniform valid choice, {machine()}, "
             f"{args.envs} envs x {args.steps} goal steps (last {tail} left out of the "
             f"returns), seed {args.seed}, mean valid slots {r[..., 0].mean():.1f}")
    text = report_text(title, ["chosen frontier", "goal steps", "distance (m)",
                               "m^2 per step", "successes per 100 steps", "reward per step",
                               f"return gap over spread, gamma {args.gamma}"], rows)
    if policies:
        uniform = (1 / r[..., 0][many]).mean()
        prows = [["uniform"] + [f"{uniform:.3f}"] * 4] + [
            [n] + [f"{r[..., 8 + 4 * j + k][many].mean():.3f}" for k in range(4)]
            for j, n in enumerate(policies)]
        text += "\n" + report_text("Frontier policies over the goal steps with two or more "
                                   "valid slots: mean probability of each kind",
                                   ["policy"] + [f"p({g})" for g in GROUPS], prows)
    (RESULTS / "frontier_signal.txt").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
