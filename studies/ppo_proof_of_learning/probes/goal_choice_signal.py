"""How much a corner choice moves the explored area of its goal step, with and without
the test-time strategies in the training envs.

    python studies/ppo_proof_of_learning/probes/goal_choice_signal.py
    # table + results/goal_choice_signal.txt; --steps 4 --envs 2: a quick look
    python studies/ppo_proof_of_learning/probes/goal_choice_signal.py \
        --policy run5=outputs/train/<run>/policy.pt

Runs the PPO training env of run 5 (``RUN_ENVS[5]`` of ``study.py``, the env of the
former ``proof_of_learning_plain_train``: the four local-map corners, reward type 1, gt
detector, 64 train houses) with uniformly random corners for ``--steps`` goal steps of 25
low-level steps in each of ``--envs`` envs, once with ``train.enhance`` all on (as
proof-of-learning runs 1-4 trained) and once all off (the default since). For every goal
step it reads the explored fraction of the local map's quadrant the chosen corner lies in
and of the other three, and the m^2 the step explored and its reward (also averaged per
corner, for a corner that is better whatever the map). A PPO policy can only learn a
corner choice whose consequence shows in its reward: where the least- and the
most-explored quadrant explore alike, and the slope of the explored area on the chosen
quadrant's explored fraction (above the mean of the four; least squares with the mean
fraction and the episode step as covariates) is near 0, the map holds nothing to learn.
``--policy NAME=PATH`` (repeatable) also reports, over the strategies-off goal steps, the
mean probability a trained corner policy gives the least- and the most-explored
quadrant's corner, and each corner.
"""

from __future__ import annotations

import argparse

import torch
from goal_step_rollout import goal_step_rows, policies_from_args
from study import RESULTS, RUN_ENVS, machine, report_text
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.nav.unexplored_corner_goal import quadrant_explored
from torchnav.perception.map_observation import MapObservation
from torchnav.policy.actor_critic import ActorCritic


def goal_steps(enhance: bool, envs: int, steps: int, seed: int,
               policies: dict[str, ActorCritic]) -> tuple[torch.Tensor, dict]:
    """Return (N, 8) rows: the chosen and the mean quadrant's explored fraction, the m^2
    explored, the reward, the episode step, whether the chosen quadrant was the least /
    the most explored, and the corner; and per policy (N, 6) its probabilities of the least- and
    the most-explored quadrant's corner and of each corner."""
    views = {n: MapObservation(ac.spec.obs) for n, ac in policies.items()}  # each its own map

    def act(td: TensorDictBase, gen: torch.Generator) -> TensorDictBase:
        return td.set(keys.GOAL_INDEX, torch.randint(0, 4, (envs,), generator=gen))

    def row(td: TensorDictBase, nxt: TensorDictBase) -> torch.Tensor:
        q, a = quadrant_explored(td[keys.LOCAL_MAP]), td[keys.GOAL_INDEX]
        chosen = q.gather(1, a[:, None])[:, 0]
        cols = [torch.stack([chosen, q.mean(1), nxt[keys.EXPLORED_AREA] - td[keys.EXPLORED_AREA],
                             nxt["reward"][:, 0], td[keys.EPISODE_STEPS].float(),
                             (chosen <= q.min(1).values).float(),
                             (chosen >= q.max(1).values).float(), a.float()], 1)]
        with torch.no_grad():
            for n, ac in policies.items():
                p = ac.act(views[n](td.clone()))["logits"].softmax(-1)
                cols.append(torch.cat([p.gather(1, q.argmin(1, True)),
                                       p.gather(1, q.argmax(1, True)), p], 1))
        return torch.cat(cols, 1)

    overrides = RUN_ENVS[5] + [
        f"train.enhance.{k}={enhance}" for k in ("untrap", "dynamic_goal", "remapping")]
    rows = goal_step_rows(overrides, envs, steps, seed, act, row,
                          f"enhance {'on' if enhance else 'off'}").flatten(0, 1)
    return rows[:, :8], {n: rows[:, 8 + 6 * i: 14 + 6 * i] for i, n in enumerate(policies)}


def signal_row(enhance: bool, r: torch.Tensor) -> list:
    """Return one table row of the goal steps ``r`` (see :func:`goal_steps`)."""
    chosen, mean, area, reward, ep, least, most, corner = r.T
    x = torch.stack([torch.ones_like(mean), mean, chosen - mean, ep / 500], 1)
    slope = torch.linalg.lstsq(x, area[:, None]).solution[2, 0]
    lo, hi = least.bool(), most.bool()
    return ["on" if enhance else "off", len(r), f"{area.mean():.2f}", f"{slope:+.2f}",
            f"{area[lo].mean():.2f} ({int(lo.sum())})", f"{area[hi].mean():.2f} "
            f"({int(hi.sum())})", f"{reward[lo].mean():.3f}", f"{reward[hi].mean():.3f}",
            f"{reward.std():.3f}",
            " ".join(f"{area[corner == k].mean():.1f}" for k in range(4)),
            " ".join(f"{reward[corner == k].mean():.3f}" for k in range(4))]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--steps", type=int, default=80)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=PATH")
    args = ap.parse_args()
    policies = policies_from_args(ap, args.policy)
    on, _ = goal_steps(True, args.envs, args.steps, args.seed, {})
    off, probs = goal_steps(False, args.envs, args.steps, args.seed, policies)
    rows = [signal_row(True, on), signal_row(False, off)]
    header = ["test-time strategies in training", "goal steps", "m^2 per step", "slope m^2",
              "m^2, least-explored chosen (n)", "m^2, most-explored chosen (n)",
              "reward, least", "reward, most", "reward sd", "m^2 per corner 0-3",
              "reward per corner 0-3"]
    text = report_text(f"Corner choice and explored area per goal step, {machine()}, uniform "
                       f"corners, {args.envs} envs x {args.steps} goal steps, seed {args.seed}",
                       header, rows)
    if probs:
        header = ["policy", "p(least-explored corner)", "p(most-explored corner)",
                  "p per corner"]
        table = [[n, f"{p[:, 0].mean():.3f}", f"{p[:, 1].mean():.3f}",
                  " ".join(f"{x:.2f}" for x in p[:, 2:].mean(0))] for n, p in probs.items()]
        text += "\n" + report_text("Trained corner policies over the strategies-off goal "
                                   "steps", header, table)
    (RESULTS / "goal_choice_signal.txt").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
