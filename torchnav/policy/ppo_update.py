"""``PPOUpdate``: one PPO update (GAE + clipped objective) of an :class:`ActorCritic`.

SemExp's settings are the defaults (:class:`PPOSettings`): Adam at 2.5e-5, clip 0.2,
4 epochs, value coefficient 0.5, entropy 0.001, gradient norm 0.5, gamma 0.99 (GAE
lambda 0.95). An update computes the trunk's ``hidden`` and GAE advantages without
gradients (the trunk runs on the next observations only where they are not the
following step's observation), then runs ``epochs`` passes of shuffled minibatches through TorchRL's
``ClipPPOLoss``; in each, the trunk is run once with gradients and both heads read it.
The advantages run the network in eval mode, as the collection and the evaluations do
(BatchNorm, ResNet-18's, reads its running statistics), the loss passes in train mode
(batch statistics, which they update); the update leaves the network in eval mode, as
Stable-Baselines3's ``set_training_mode`` does around its rollouts and updates.
The learning rate is constant or decays linearly to 0 over ``total_updates``.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from torchnav import keys
from torchnav.policy.actor_critic import ActorCritic

SCHEDULES = ("constant", "linear")


@dataclass(frozen=True)
class PPOSettings:
    """PPO hyper-parameters (SemExp's defaults).

    Args:
        lr: Adam's learning rate (at the start, with the linear schedule).
        clip: PPO's clipping epsilon, in (0, 1).
        epochs: passes over the batch per update (>= 1).
        minibatch: samples per minibatch (>= 1).
        value_coef: weight of the critic's L2 loss.
        entropy_coef: weight of the entropy bonus.
        max_grad_norm: gradients are clipped to this global norm.
        gamma: discount factor.
        lmbda: GAE's lambda.
        lr_schedule: ``"constant"`` or ``"linear"`` (decays to 0 over the updates).
        normalize_advantage: normalise advantages per minibatch (in ``ClipPPOLoss``);
            False uses the raw GAE values.

    Examples:
        >>> PPOSettings(lr_schedule="linear").lr
        2.5e-05
        >>> PPOSettings(clip=1.5)
        Traceback (most recent call last):
        ...
        ValueError: clip=1.5 must be in (0, 1)
    """

    lr: float = 2.5e-5
    clip: float = 0.2
    epochs: int = 4
    minibatch: int = 32
    value_coef: float = 0.5
    entropy_coef: float = 0.001
    max_grad_norm: float = 0.5
    gamma: float = 0.99
    lmbda: float = 0.95
    lr_schedule: str = "constant"
    normalize_advantage: bool = True  # per minibatch, in ClipPPOLoss; false: raw GAE

    def __post_init__(self):
        if self.lr_schedule not in SCHEDULES:
            raise ValueError(f"lr_schedule={self.lr_schedule!r}; allowed: {list(SCHEDULES)}")
        if not 0 < self.clip < 1:
            raise ValueError(f"clip={self.clip} must be in (0, 1)")
        if self.epochs < 1 or self.minibatch < 1:
            raise ValueError(f"epochs={self.epochs} and minibatch={self.minibatch} must be >= 1")


class PPOUpdate:
    """Optimizer, schedule, GAE and clipped loss of one actor-critic; see the module doc.

    Args:
        ac: the actor-critic to train (its parameters are the optimizer's).
        settings: the hyper-parameters.
        total_updates: updates of the whole run; the linear schedule reaches 0 there.

    Examples:
        >>> from torchnav.policy.actor_critic import ActorCritic, PolicySpec
        >>> ac = ActorCritic(PolicySpec(network="semexp", pool=1))
        >>> upd = PPOUpdate(ac, PPOSettings(minibatch=4, epochs=1), total_updates=10)
        >>> upd.settings.clip, len(upd.optimizer.param_groups)
        (0.2, 1)
    """

    def __init__(self, ac: ActorCritic, settings: PPOSettings = PPOSettings(),
                 total_updates: int = 1):
        self.ac, self.settings = ac, settings
        self.loss = ClipPPOLoss(ac.actor, ac.critic, clip_epsilon=settings.clip,
                                entropy_coeff=settings.entropy_coef,
                                critic_coeff=settings.value_coef, loss_critic_type="l2",
                                normalize_advantage=settings.normalize_advantage)
        self.loss.set_keys(action=ac.spec.action_key, sample_log_prob=ac.log_prob_key)
        self.gae = GAE(gamma=settings.gamma, lmbda=settings.lmbda, value_network=ac.critic)
        fused = next(ac.parameters()).device.type in ("cpu", "cuda")  # 6% off a ViT update
        self.optimizer = torch.optim.Adam(ac.parameters(), lr=settings.lr, eps=1e-5,
                                          fused=fused)
        total = max(1, total_updates)
        decay = (lambda i: max(0.0, 1.0 - i / total)) if settings.lr_schedule == "linear" \
            else (lambda i: 1.0)
        self.scheduler = torch.optim.lr_scheduler.LambdaLR(self.optimizer, decay)
        self._keep = sorted({*ac.trunk.in_keys, *ac.actor.in_keys, ac.spec.action_key,
                             ac.log_prob_key, "advantage", "value_target", "state_value"}
                            - {keys.HIDDEN}, key=str)

    def advantages(self, batch: TensorDictBase) -> TensorDictBase:
        """Write ``advantage`` and ``value_target`` into a (B, T) collector batch (the
        network in eval mode)."""
        self.ac.eval()
        with torch.no_grad():
            self.ac.trunk(batch)
            self._next_hidden(batch)
            self.gae(batch)
        return batch

    def _next_hidden(self, batch: TensorDictBase) -> None:
        """Write the trunk's ``hidden`` of ``batch["next"]``: a step's next observation is
        the following step's observation unless the episode ended (then the following
        one is a reset's), so the trunk runs only on the next observations that differ
        from their successor's (each batch row's last step, the ends of episodes): in
        eval mode a sample's features do not depend on the others in its batch."""
        nxt = batch["next"]
        if batch.ndim != 2 or batch.shape[1] < 2:
            self.ac.trunk(nxt)
            return
        fresh = torch.ones(batch.shape, dtype=torch.bool, device=batch.device)
        fresh[:, :-1] = False
        for key in self.ac.trunk.in_keys:
            a, b = nxt[key][:, :-1], batch[key][:, 1:]
            fresh[:, :-1] |= (a != b).reshape(*a.shape[:2], -1).any(-1)
        hidden = batch[keys.HIDDEN]
        out = torch.empty_like(hidden)
        out[:, :-1] = hidden[:, 1:]
        rest = nxt[fresh]
        self.ac.trunk(rest)
        out[fresh] = rest[keys.HIDDEN]
        nxt.set(keys.HIDDEN, out)

    def losses(self, minibatch: TensorDictBase) -> TensorDictBase:
        """Return ClipPPOLoss's output on ``minibatch`` (runs the trunk with gradients)."""
        self.ac.trunk(minibatch)
        return self.loss(minibatch)

    def __call__(self, batch: TensorDictBase) -> dict[str, float]:
        """Run one update on ``batch``; return the mean losses and the learning rate.
        The network runs the losses in train mode and is left in eval mode."""
        s = self.settings
        flat = self.advantages(batch).select(*self._keep).reshape(-1)
        sums: dict[str, float] = {}
        count = 0
        self.ac.train()
        for _ in range(s.epochs):
            for idx in torch.randperm(flat.shape[0]).split(s.minibatch):
                out = self.losses(flat[idx])
                total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]
                self.optimizer.zero_grad()
                total.backward()
                grad = torch.nn.utils.clip_grad_norm_(self.ac.parameters(), s.max_grad_norm)
                self.optimizer.step()
                for k in ("loss_objective", "loss_critic", "loss_entropy", "entropy",
                          "clip_fraction"):
                    sums[k] = sums.get(k, 0.0) + float(out[k].detach())
                sums["grad_norm"] = sums.get("grad_norm", 0.0) + float(grad)
                count += 1
        self.ac.eval()
        lr = self.optimizer.param_groups[0]["lr"]
        self.scheduler.step()
        return {**{k: v / count for k, v in sums.items()}, "lr": lr}

    def state_dict(self) -> dict:
        return {"optimizer": self.optimizer.state_dict(),
                "scheduler": self.scheduler.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        self.optimizer.load_state_dict(state["optimizer"])
        self.scheduler.load_state_dict(state["scheduler"])
