"""Where continuous goal policies send their goals, over the same goal steps.

    python studies/ppo_proof_of_learning/probes/goal_spread.py \
        --policy before=outputs/train/<run>/policy_init.pt \
        --policy after=outputs/train/<run>/policy.pt      # table + results/goal_spread.txt

Runs the PPO training env of ``--experiment`` (default run 14's; this study's experiments
included) with uniform random goals (the random-goal policy's rule) and, at each goal
step's observation, draws ``--samples`` goals from every ``--policy`` (continuous
action). Reported per policy, with uniform goals as the reference row: the share of far
goals (more than 0.3 of the local map from its centre, the agent, in either coordinate:
3.6 m at M = 240), the mean distance of a goal from the centre, the mean distance of each
observation's mean goal from the centre (a shift to one side) and that mean goal's sd
over observations (how much the choice depends on the map), all in fractions of the local
map's side.
"""

from __future__ import annotations

import argparse

import torch
from goal_step_rollout import goal_step_rows, policies_from_args
from study import RESULTS, machine, report_text
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.policy.actor_critic import ActorCritic

FAR = 0.3


def spread_row(goals: torch.Tensor) -> list[str]:
    """Return the table cells of ``goals`` (S samples, N observations, 2) in [0, 1]^2."""
    off = goals - 0.5
    far = (off.abs().amax(-1) > FAR).float().mean()
    mean_goal = goals.mean(0)
    return [f"{far:.3f}", f"{off.norm(dim=-1).mean():.3f}",
            f"{(mean_goal - 0.5).norm(dim=-1).mean():.3f}",
            f"{mean_goal.std(0).mean():.3f}"]


def policy_goals(experiment: str, envs: int, steps: int, seed: int, samples: int,
                 policies: dict[str, ActorCritic]) -> dict[str, torch.Tensor]:
    """Return {name: (samples, steps * envs, 2)} goals of uniform draws ("uniform") and of
    each policy, at the observations of a uniform-goal rollout."""
    def act(td: TensorDictBase, gen: torch.Generator) -> TensorDictBase:
        return td.set(keys.GOAL, torch.rand(envs, 2, generator=gen))

    def row(td: TensorDictBase, nxt: TensorDictBase) -> torch.Tensor:
        out = [torch.rand(samples, envs, 2)]
        with torch.no_grad():
            for ac in policies.values():
                obs = td.exclude(keys.GOAL, ac.log_prob_key)
                out.append(ac.actor.get_dist(ac.trunk(obs)).sample((samples,)))
        return torch.stack(out, -1)  # (samples, envs, 2, 1 + policies)

    torch.manual_seed(seed)
    r = goal_step_rows([f"experiment={experiment}"], envs, steps, seed, act, row, "goal steps")
    r = r.permute(1, 0, 2, 3, 4).reshape(samples, steps * envs, 2, -1)
    return {n: r[..., i] for i, n in enumerate(["uniform", *policies])}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--experiment", default="proof_of_learning_beta_free")
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--samples", type=int, default=64)
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=PATH")
    args = ap.parse_args()
    policies = policies_from_args(ap, args.policy)
    bad = {n: ac.spec.action for n, ac in policies.items() if ac.spec.action != "continuous"}
    if bad or not policies:
        ap.error(f"--policy {bad or args.policy}: give one or more, each with action "
                 "'continuous'")
    goals = policy_goals(args.experiment, args.envs, args.steps, args.seed, args.samples,
                         policies)
    rows = [[n, *spread_row(g)] for n, g in goals.items()]
    title = (f"Goal spread at the observations of {args.experiment} under uniform goals, "
             f"{machine()}, {args.envs} envs x {args.steps} goal steps, {args.samples} "
             f"goals per observation, seed {args.seed}")
    text = report_text(title, ["policy", f"far share (> {FAR} off centre)",
                               "goal distance from centre", "mean goal's distance",
                               "mean goal's sd over observations"], rows)
    (RESULTS / "goal_spread.txt").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
