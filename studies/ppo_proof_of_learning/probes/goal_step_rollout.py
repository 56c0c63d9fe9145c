"""Goal steps of a PPO training env under a hand-made goal rule, for the signal probes.

    from goal_step_rollout import goal_step_rows
    rows = goal_step_rows(["experiment=proof_of_learning_beta_free"], envs=2, steps=3,
                          seed=5, act=..., row=...)   # (3, 2, F)

Builds the envs ``train_ppo`` trains in for the given hydra overrides (its split, houses,
reward, strategies; this study's experiments included: ``study.compose_config``), lets
``act(td, generator)`` set each goal step's action, and stacks ``row(td, next_td)`` of
every step: ``td`` a copy of the observation the step started from (with the action),
``next_td`` the one it ended on. An env whose episode ends is reset in place, so the rows
run on across episodes (``done`` marks the last step); ``discounted_returns`` sums their
rewards to each episode's end.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import replace

import torch
from study import compose_config
from tensordict import TensorDictBase
from torchrl.envs.utils import step_mdp
from tqdm import tqdm

from torchnav.chains import policy_env, policy_spec
from torchnav.policy.actor_critic import ActorCritic
from torchnav.policy.checkpoint import load_actor_critic
from torchnav.training import training_env_options


def goal_step_rows(overrides: list[str], envs: int, steps: int, seed: int,
                   act: Callable[[TensorDictBase, torch.Generator], TensorDictBase],
                   row: Callable[[TensorDictBase, TensorDictBase], torch.Tensor],
                   desc: str = "goal steps") -> torch.Tensor:
    """Return (steps, envs, F): ``row`` of each goal step; see the module doc."""
    cfg = compose_config("train_ppo", overrides)
    options, reward = training_env_options(cfg)
    env = policy_env(policy_spec(cfg), replace(options, num_envs=envs), **reward)
    env.set_seed(seed)
    gen = torch.Generator().manual_seed(seed)
    td, rows = env.reset(), []
    for _ in tqdm(range(steps), desc=desc):
        td = act(td, gen)
        start = td.clone()
        out = env.step(td)
        rows.append(row(start, out["next"]))
        td = step_mdp(out)
        if out["next", "done"].any():
            td = env.reset(td.set("_reset", out["next", "done"].clone()))
    env.close()
    return torch.stack(rows)


def discounted_returns(reward: torch.Tensor, done: torch.Tensor, gamma: float) -> torch.Tensor:
    """Return (T, B) the discounted sum of ``reward`` (T, B) to each episode's end.

    >>> discounted_returns(torch.tensor([[1.0], [1.0], [1.0]]),
    ...                    torch.tensor([[0.0], [1.0], [0.0]]), 0.5)[:, 0].tolist()
    [1.5, 1.0, 1.0]
    """
    out, acc = torch.zeros_like(reward), torch.zeros_like(reward[0])
    for t in reversed(range(len(reward))):
        acc = reward[t] + gamma * acc * (1 - done[t])
        out[t] = acc
    return out


def policies_from_args(ap: argparse.ArgumentParser, entries: list[str]
                       ) -> dict[str, ActorCritic]:
    """Return {name: policy} of ``--policy NAME=PATH`` entries (an argparse error if one
    lacks its ``=``)."""
    if any("=" not in a for a in entries):
        ap.error(f"--policy={entries} must be NAME=PATH entries")
    return {n: load_actor_critic(p) for n, p in (a.split("=", 1) for a in entries)}
