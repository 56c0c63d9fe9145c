"""Stock TorchRL PPO loop against the library trainer: low-level env-steps/s, same settings.

    python benchmarks/stock_ppo_throughput.py                  # semexp and resnet18, 1 worker
    python benchmarks/stock_ppo_throughput.py --networks semexp --envs 4 --horizon 5

The stock loop is TorchRL's own pieces over ``policy_env`` and the library's
actor-critic (``get_policy_operator`` / ``get_value_operator``): ``Collector``,
``GAE``, a ``ReplayBuffer`` of the batch, ``ClipPPOLoss``, Adam, with the trainer's
settings (``conf/train_ppo``: 4 epochs, minibatch 32, ...) and its slim env. The library trainer
(``PPOTrainer``, ``benchmarks/train_throughput.py``'s measurement) runs the trunk once
per minibatch for both heads, the stock loss once per head. Both run the first
iteration untimed; the order alternates per network. Writes
``benchmarks/results/stock_ppo_throughput.txt``.
"""

from __future__ import annotations

import argparse
import time

import torch
from report import machine, write_report
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers import SamplerWithoutReplacement
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE
from train_throughput import RESULTS, measure

from torchnav import keys
from torchnav.chains import policy_env, policy_spec
from torchnav.policy.actor_critic import ActorCritic
from torchnav.policy.ppo_update import PPOSettings
from torchnav.recipe_config import compose_config
from torchnav.training import training_env_options

STOCK_RESULTS = RESULTS.with_name("stock_ppo_throughput.txt")


def measure_stock(network: str, envs: int, scenes: int, horizon: int, iterations: int) -> dict:
    """Return env-steps/s and the collection / update seconds of the stock loop."""
    cfg = compose_config("train_ppo", [f"network={network}", f"train.num_envs={envs}",
                                       f"train.num_scenes={scenes}", f"train.horizon={horizon}"])
    torch.manual_seed(cfg.seed)
    spec, s = policy_spec(cfg), PPOSettings(**cfg.train.ppo)
    options, reward = training_env_options(cfg)
    ac = ActorCritic(spec)
    policy, value = ac.get_policy_operator(), ac.get_value_operator()
    collector = Collector(policy_env(spec, options, **reward, slim=True), policy,
                          frames_per_batch=envs * horizon, total_frames=-1,
                          reset_at_each_iter=True, auto_register_policy_transforms=False)
    advantage = GAE(gamma=s.gamma, lmbda=s.lmbda, value_network=value,
                    deactivate_vmap=True)  # vmap cannot run ResNet-18's BatchNorm
    buffer = ReplayBuffer(storage=LazyTensorStorage(envs * horizon),
                          sampler=SamplerWithoutReplacement(), batch_size=s.minibatch)
    loss = ClipPPOLoss(policy, value, clip_epsilon=s.clip, entropy_coeff=s.entropy_coef,
                       critic_coeff=s.value_coef, loss_critic_type="l2",
                       normalize_advantage=s.normalize_advantage)
    loss.set_keys(action=spec.action_key, sample_log_prob=ac.log_prob_key)
    optimizer = torch.optim.Adam(ac.parameters(), lr=s.lr, eps=1e-5)
    batches = iter(collector)
    collect = update = steps = 0.0
    for i in range(iterations + 1):  # the first iteration warms up
        t0 = time.perf_counter()
        batch = next(batches)
        t1 = time.perf_counter()
        with torch.no_grad():
            advantage(batch)
        buffer.extend(batch.reshape(-1))
        for _ in range(s.epochs):
            for minibatch in buffer:
                out = loss(minibatch)
                optimizer.zero_grad()
                (out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]).backward()
                torch.nn.utils.clip_grad_norm_(ac.parameters(), s.max_grad_norm)
                optimizer.step()
        collector.update_policy_weights_()
        t2 = time.perf_counter()
        if i:
            collect, update = collect + t1 - t0, update + t2 - t1
            steps += float(batch["next", keys.MACRO_STEPS].sum())
    collector.shutdown()
    return {"steps_s": steps / (collect + update), "collect": collect, "update": update,
            "steps": steps}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--envs", type=int, default=8)
    ap.add_argument("--scenes", type=int, default=4)
    ap.add_argument("--horizon", type=int, default=10)
    ap.add_argument("--iterations", type=int, default=2)
    ap.add_argument("--networks", nargs="+", default=["semexp", "resnet18"])
    args = ap.parse_args()
    threads = torch.get_num_threads()
    runs = {"library trainer": lambda n: measure(n, 1, args.envs, args.scenes, args.horizon,
                                                 args.iterations),
            "stock TorchRL loop": lambda n: measure_stock(n, args.envs, args.scenes,
                                                          args.horizon, args.iterations)}
    rows = []
    for k, net in enumerate(args.networks):
        order = list(runs) if k % 2 == 0 else list(runs)[::-1]
        for name in order:
            r = runs[name](net)
            torch.set_num_threads(threads)
            rows.append([net, name, f"{r['steps_s']:.1f}", f"{r['steps']:.0f}",
                         f"{r['collect']:.1f}", f"{r['update']:.1f}"])
            print(rows[-1], flush=True)
    title = (f"PPO loops, 1 worker, {args.envs} envs, horizon {args.horizon} x 25, "
             f"{args.iterations} timed iterations, {machine()}")
    print(write_report(STOCK_RESULTS, title, ["network", "loop", "env-steps/s", "steps timed",
                                              "collect s", "update s"], rows))


if __name__ == "__main__":
    main()
