"""``policy_env``: the navigation env as a learned policy sees it.

On top of :func:`~torchnav.nav.navigation_env.navigation_env` (the whole inner loop
and the macro step) it adds, once per high-level step: the reward
(:class:`~torchnav.rewards.ObjectNavReward`), the policy's map encoding
(:class:`~torchnav.perception.map_observation.MapObservation`), the frontier slots for
the frontier action space and the candidate lookup for the discrete ones, so the env's
action is the actor's output (``goal`` or ``goal_index``).

>>> from torchnav.policy.actor_critic import PolicySpec
>>> env = policy_env(PolicySpec(action="discrete"), "val_mini", num_envs=2, macro_steps=2)
>>> list(env.action_keys), env.reset()["map_rgb"].shape
(['goal_index'], torch.Size([2, 3, 240, 240]))
"""

from __future__ import annotations

from torchrl.envs import TransformedEnv

from torchnav.nav.navigation_env import navigation_env
from torchnav.perception.map_observation import MapObservation
from torchnav.policy.actor_critic import PolicySpec
from torchnav.policy.candidate_goal import CandidateGoal
from torchnav.policy.frontier_candidates import FrontierCandidates
from torchnav.rewards import ObjectNavReward


def policy_env(spec: PolicySpec, split: str = "train", num_envs: int = 1,
               reward: str = "type1", reward_options: dict | None = None,
               **navigation_options) -> TransformedEnv:
    """Return the env for policy ``spec``; ``navigation_options`` go to navigation_env."""
    top = [ObjectNavReward(reward, **(reward_options or {})), MapObservation(spec.obs)]
    if spec.action == "frontier":
        top.append(FrontierCandidates(spec.num_frontiers, spec.map_size))
    if spec.action != "continuous":
        top.append(CandidateGoal(spec.candidates if spec.action == "discrete"
                                 else spec.num_frontiers))
    return navigation_env(split, num_envs, map_size=spec.map_size,
                          height_map=spec.obs == "height", top=top, **navigation_options)
