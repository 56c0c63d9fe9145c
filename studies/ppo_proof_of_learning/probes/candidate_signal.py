"""What each fixed goal candidate earns in its goal step, and how clearly its return
tells the near candidates from the far ones.

    python studies/ppo_proof_of_learning/probes/candidate_signal.py
    # table + results/candidate_signal.txt; --steps 4 --envs 2: a quick look

Runs the PPO training env of the train_ppo config the hydra ``overrides`` name (default
run 11's, ``RUN_ENVS[11]`` of ``study.py``: the four local-map corners and four short
hops, reward type 2, no test-time strategies, 64 train houses; any discrete action) with
a uniformly random candidate every goal step, the untrained policy's rule. Candidates are
grouped in rings by their distance from the agent (the local map's centre, where it sits
when it picks a goal: the largest of the two coordinate offsets). Per ring: m^2 explored,
successes and reward per goal step; and for the nearest against the farthest ring, the
gap of the mean discounted return (``gamma`` 0, 0.9, 0.99) in units of the return's
spread, the per-sample signal a policy gradient that leaves the map aside has to learn
from.
"""

from __future__ import annotations

import argparse

import torch
from goal_step_rollout import discounted_returns, goal_step_rows
from study import RESULTS, RUN_ENVS, compose_config, machine, report_text
from tensordict import TensorDictBase

from torchnav import keys
from torchnav.chains import policy_spec

GAMMAS = (0.0, 0.9, 0.99)


def candidate_steps(overrides: list[str], envs: int, steps: int, seed: int
                    ) -> tuple[torch.Tensor, torch.Tensor]:
    """Return (steps, envs, 5) rows (candidate, m^2 explored, success, reward, done) of
    uniformly random candidates, and the (K,) ring of each candidate (0 = nearest)."""
    spec = policy_spec(compose_config("train_ppo", overrides))
    if spec.action != "discrete":
        raise ValueError(f"overrides {overrides} give action={spec.action!r}; "
                         "allowed: a config with action=discrete")
    offset = (torch.tensor(spec.candidates) - 0.5).abs().amax(1)
    ring = torch.unique(offset.round(decimals=3), return_inverse=True)[1]

    def act(td: TensorDictBase, gen: torch.Generator) -> TensorDictBase:
        return td.set(keys.GOAL_INDEX, torch.randint(0, len(ring), (envs,), generator=gen))

    def row(td: TensorDictBase, nxt: TensorDictBase) -> torch.Tensor:
        return torch.stack([td[keys.GOAL_INDEX].float(),
                            nxt[keys.EXPLORED_AREA] - td[keys.EXPLORED_AREA],
                            nxt[keys.SUCCESS].float(), nxt["reward"][:, 0],
                            nxt["done"][:, 0].float()], 1)

    return goal_step_rows(overrides, envs, steps, seed, act, row, "candidates"), ring


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("overrides", nargs="*", help="train_ppo overrides (default: run 11's)")
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--seed", type=int, default=5)
    args = ap.parse_args()
    overrides = args.overrides or RUN_ENVS[11]
    name = " ".join(args.overrides) or "run 11 (proof_of_learning_two_rings)"
    r, ring = candidate_steps(overrides, args.envs, args.steps, args.seed)
    tail = min(15, args.steps - 1)
    step_ring = ring[r[..., 0].long()]
    rows = []
    for k in range(int(ring.max()) + 1):
        m = step_ring == k
        rows.append([k, int((ring == k).sum()), int(m.sum()), f"{r[..., 1][m].mean():.2f}",
                     f"{100 * r[..., 2][m].mean():.1f}", f"{r[..., 3][m].mean():.3f}"])
    gaps = []
    for g in GAMMAS:
        ret = discounted_returns(r[..., 3], r[..., 4], g)[:-tail]
        near, far = step_ring[:-tail] == 0, step_ring[:-tail] == ring.max()
        gaps.append(f"{(ret[far].mean() - ret[near].mean()) / ret.std():+.3f}")
    title = (f"Fixed goal candidates of {name} under uniform choice, {machine()}, "
             f"{args.envs} envs x {args.steps} goal steps, seed {args.seed}")
    text = report_text(title, ["ring (0 = nearest)", "candidates", "goal steps",
                               "m^2 per step", "successes per 100 steps", "reward per step"],
                       rows)
    text += "\n" + report_text("Farthest minus nearest ring: mean discounted return over "
                               "its spread", [f"gamma {g}" for g in GAMMAS], [gaps])
    (RESULTS / "candidate_signal.txt").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
