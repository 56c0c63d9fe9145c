"""A synthetic frontier bandit for the tests that the frontier action can learn (not a
test module).

One-step episodes on a blank map with 2-8 valid frontier slots of uniform random
features; the right slot is the valid one with the largest size feature, and the reward
is ``gap`` for it plus Gaussian noise of sd ``noise``. :func:`bandit_curve` trains a
fresh frontier actor-critic through :class:`~torchnav.policy.ppo_update.PPOUpdate` and
returns the right slot's mean probability on a fixed test batch along the way. (The
proof-of-learning study's ``probes/frontier_bandit.py`` runs it at a training run's
signal to noise.)
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from torchnav import keys
from torchnav.policy.actor_critic import ActorCritic, PolicySpec
from torchnav.policy.frontier_candidates import NUM_FRONTIER_FEATURES
from torchnav.policy.ppo_update import PPOSettings, PPOUpdate

SLOTS = 8


def bandit_batch(n: int, map_size: int, g: torch.Generator) -> tuple[TensorDict, torch.Tensor]:
    """Return ``n`` one-step episodes (batch (n, 1)) and (n,) the right slot of each."""
    valid = torch.arange(SLOTS) < torch.randint(2, SLOTS + 1, (n, 1), generator=g)
    feats = torch.rand(n, SLOTS, NUM_FRONTIER_FEATURES, generator=g) * valid[..., None]
    right = feats[..., 2].masked_fill(~valid, -1.0).argmax(1)
    obs = {keys.MAP_RGB: torch.zeros(n, 1, 3, map_size, map_size, dtype=torch.uint8),
           keys.ORIENTATION: torch.zeros(n, 1, dtype=torch.long),
           keys.GOAL_CATEGORY: torch.zeros(n, 1, dtype=torch.long),
           keys.FRONTIER_FEATURES: feats[:, None], keys.FRONTIER_MASK: valid[:, None]}
    done = torch.ones(n, 1, 1, dtype=torch.bool)
    nxt = TensorDict({**obs, "done": done, "terminated": done.clone()}, [n, 1])
    return TensorDict({**obs, "next": nxt}, [n, 1]), right


def right_probability(ac: ActorCritic, batch: TensorDict, right: torch.Tensor) -> float:
    """Return the mean probability that ``ac`` gives each episode's right slot."""
    with torch.no_grad():
        logits = ac.policy(batch.clone())["logits"][:, 0]
    p = logits.masked_fill(~batch[keys.FRONTIER_MASK][:, 0], -float("inf")).softmax(-1)
    return float(p.gather(1, right[:, None]).mean())


def bandit_curve(settings: PPOSettings, gap: float, noise: float, updates: int,
                 samples: int = 160, every: int = 10, seed: int = 0, map_size: int = 48
                 ) -> list[float]:
    """Return the right slot's probability before training and after every ``every``
    of ``updates`` PPO updates of ``samples`` episodes each (SemExp's CNN)."""
    if gap <= 0 or noise < 0:
        raise ValueError(f"gap={gap} must be > 0 and noise={noise} >= 0")
    if updates < 1 or every < 1 or samples < 1:
        raise ValueError(f"updates={updates}, every={every} and samples={samples} must be >= 1")
    torch.manual_seed(seed)
    g = torch.Generator().manual_seed(seed)
    ac = ActorCritic(PolicySpec(action="frontier", network="semexp", map_size=map_size))
    upd = PPOUpdate(ac, settings, total_updates=updates)
    test, test_right = bandit_batch(256, map_size, g)
    curve = [right_probability(ac, test, test_right)]
    for i in range(updates):
        batch, right = bandit_batch(samples, map_size, g)
        ac.act(batch)
        reward = gap * (batch[keys.GOAL_INDEX][:, 0] == right).float()
        reward = reward + noise * torch.randn(samples, generator=g)
        batch["next", "reward"] = reward.view(-1, 1, 1)
        upd(batch)
        if (i + 1) % every == 0:
            curve.append(right_probability(ac, test, test_right))
    return curve
