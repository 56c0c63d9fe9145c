"""The library's actor-critic in TorchRL's stock PPO loop: Collector, GAE, replay buffer,
ClipPPOLoss, over ``policy_env``, with nothing of the library's own update."""

import pytest
import torch
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers import SamplerWithoutReplacement
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from torchnav.chains import NavigationOptions, policy_env
from torchnav.policy.actor_critic import ActorCritic, PolicySpec


@pytest.mark.parametrize("action, network", [("continuous", "semexp"), ("discrete", "semexp"),
                                             ("frontier", "semexp"), ("discrete", "resnet18")])
def test_one_iteration_of_the_stock_ppo_loop_trains_the_network(action, network, store):
    spec = PolicySpec(action=action, obs="compressed", network=network, pool=4)
    env = policy_env(spec, NavigationOptions("val_mini", num_envs=2, macro_steps=2,
                                             max_steps=20), store=store)
    torch.manual_seed(0)
    ac = ActorCritic(spec)
    policy, value = ac.get_policy_operator(), ac.get_value_operator()
    collector = Collector(env, policy, frames_per_batch=8, total_frames=8,
                          auto_register_policy_transforms=False)
    advantage = GAE(gamma=0.99, lmbda=0.95, value_network=value, deactivate_vmap=True)
    buffer = ReplayBuffer(storage=LazyTensorStorage(8), sampler=SamplerWithoutReplacement(),
                          batch_size=4)
    loss = ClipPPOLoss(policy, value)
    loss.set_keys(action=spec.action_key, sample_log_prob=ac.log_prob_key)
    optimizer = torch.optim.Adam(loss.parameters(), lr=1e-3)
    before = [p.detach().clone() for p in ac.parameters()]
    for batch in collector:
        assert batch.shape == (2, 4)
        with torch.no_grad():
            advantage(batch)
        buffer.extend(batch.reshape(-1))
        for minibatch in buffer:
            out = loss(minibatch)
            total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
            assert torch.isfinite(total)
            optimizer.zero_grad()
            total.backward()
            optimizer.step()
    collector.shutdown()
    changed = [not torch.equal(a, b.detach()) for a, b in zip(before, ac.parameters(),
                                                              strict=True)]
    assert all(changed[:4]) and sum(changed) > len(changed) // 2  # trunk and heads trained
