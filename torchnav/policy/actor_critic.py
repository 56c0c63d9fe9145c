"""``ActorCritic``: shared-trunk actor-critic for the long-term goal, one per policy setting.

A :class:`PolicySpec` names the architecture (observation encoding, action space,
backbone, map size, ...); :class:`ActorCritic` builds it as TensorDict modules:

* ``trunk``: :class:`~torchnav.policy.map_encoder.MapEncoder` over ``map_std`` or
  ``map_rgb``, ``orientation`` and ``goal_category`` -> ``hidden``;
* ``actor``: a ``ProbabilisticActor`` on ``hidden``:
  ``continuous`` -> ``goal`` ~ Beta per coordinate (``goal_distribution="beta"``:
  concentrations 1 + softplus, so unimodal; initialised near uniform; ``"beta_free"``:
  concentrations exp(linear), initialised at exactly 1, i.e. uniform like the
  random-goal policy, and free to fall below 1, i.e. U-shaped: far goals) or SemExp's
  sigmoid of a Gaussian (``"sigmoid_gaussian"``: state-independent log std, initialised
  at N(0, 1); U-shaped once the std grows), ``discrete`` -> ``goal_index`` ~ Categorical over
  the fixed candidates, ``frontier`` -> ``goal_index`` ~ MaskedCategorical over the
  frontier slots (one logit per slot from ``hidden`` and the slot's features; empty
  slots masked);
* ``critic``: a ``ValueOperator`` on ``hidden`` -> ``state_value``;
* ``policy``: trunk then actor, what a collector runs; ``get_policy_operator()`` and
  ``get_value_operator()`` (trunk then critic) are the two networks stock TorchRL losses
  and advantage modules take (as with TorchRL's ``ActorValueOperator``). The actor alone
  reads ``hidden`` and cannot run on an env's observation.

The trunk is run once per sample and read by both heads (PPO updates run it with
gradients, then the loss's actor and critic read ``hidden``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

import torch
import torch.nn.functional as F
from tensordict import TensorDictBase
from tensordict.nn import (
    ProbabilisticTensorDictSequential,
    TensorDictModule,
    TensorDictSequential,
)
from torch import distributions as D
from torch import nn
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import MaskedCategorical, ProbabilisticActor, ValueOperator

from torchnav import keys
from torchnav.nav.candidate_goal import corner_candidates
from torchnav.policy.beta import IndependentBeta
from torchnav.policy.frontier_candidates import NUM_FRONTIER_FEATURES
from torchnav.policy.map_encoder import MapEncoder
from torchnav.policy.sigmoid_gaussian import IndependentSigmoidGaussian

OBSERVATIONS = {"standard": (keys.MAP_STD, 24), "height": (keys.MAP_STD, 24),
                "compressed": (keys.MAP_RGB, 3)}
ACTIONS = ("continuous", "discrete", "frontier")
GOAL_DISTRIBUTIONS = ("beta", "beta_free", "sigmoid_gaussian")  # of the continuous action


@dataclass(frozen=True)
class PolicySpec:
    """What a checkpoint's network is: every field must match to load it.

    Args:
        obs: map encoding, one of :data:`OBSERVATIONS`: ``"standard"`` or ``"height"``
            (``map_std``, 24 channels) or ``"compressed"`` (``map_rgb``, 3 channels).
        action: action space, one of :data:`ACTIONS`: ``"continuous"`` (a ``goal`` in
            [0, 1]^2), ``"discrete"`` (``goal_index`` into ``candidates``) or
            ``"frontier"`` (``goal_index`` into the frontier slots).
        goal_distribution: distribution of the continuous goal, one of
            :data:`GOAL_DISTRIBUTIONS` (see the module doc).
        network: map backbone, one of ``backbones.NETWORKS`` (``"resnet18"``,
            ``"vit"``, ``"semexp"``).
        map_size: side of the map observation, cells.
        pool: max-pool factor of the map before the backbone (divides ``map_size``).
        hidden: width of the trunk's output features.
        candidates: the discrete action's fixed goals, (row, col) fractions of the
            local map; default: the four map corners.
        num_frontiers: frontier slots of the frontier action.
        patches_per_side: ViT only: the map is cut into ``patches_per_side`` ^ 2
            patches.
        vit_layers: ViT only: transformer layers.
        vit_heads: ViT only: attention heads.
        vit_width: ViT only: token width.
        vit_mlp: ViT only: hidden width of the MLP blocks.

    Examples:
        >>> spec = PolicySpec(action="discrete", network="semexp")
        >>> spec.action_key, spec.num_choices
        ('goal_index', 4)
        >>> spec.mismatch(PolicySpec(action="discrete", network="resnet18").as_dict())
        ['network']
    """

    obs: str = "compressed"  # one of OBSERVATIONS
    action: str = "continuous"  # one of ACTIONS
    goal_distribution: str = "beta"  # continuous: one of GOAL_DISTRIBUTIONS
    network: str = "resnet18"  # one of backbones.NETWORKS
    map_size: int = 240
    pool: int = 2  # max-pool factor of the map before the backbone
    hidden: int = 256
    candidates: tuple = field(default_factory=lambda: tuple(corner_candidates()))  # discrete
    num_frontiers: int = 8  # frontier slots
    patches_per_side: int = 4  # ViT: 4 x 4 = 16 patches
    vit_layers: int = 12
    vit_heads: int = 12
    vit_width: int = 768
    vit_mlp: int = 3072

    def __post_init__(self):
        if self.obs not in OBSERVATIONS:
            raise ValueError(f"obs={self.obs!r} is unknown; allowed: {list(OBSERVATIONS)}")
        if self.action not in ACTIONS:
            raise ValueError(f"action={self.action!r} is unknown; allowed: {list(ACTIONS)}")
        if self.goal_distribution not in GOAL_DISTRIBUTIONS:
            raise ValueError(f"goal_distribution={self.goal_distribution!r} is unknown; "
                             f"allowed: {list(GOAL_DISTRIBUTIONS)}")
        object.__setattr__(self, "candidates", tuple(tuple(float(v) for v in c)
                                                     for c in self.candidates))

    @property
    def action_key(self) -> str:
        return keys.GOAL if self.action == "continuous" else keys.GOAL_INDEX

    @property
    def num_choices(self) -> int:
        return len(self.candidates) if self.action == "discrete" else self.num_frontiers

    def as_dict(self) -> dict:
        d = asdict(self)
        d["candidates"] = [list(c) for c in self.candidates]
        return d

    def mismatch(self, other: dict) -> list[str]:
        """Return the fields whose value differs in ``other`` (a stored ``as_dict``)."""
        mine = self.as_dict()
        return [f.name for f in fields(self) if mine[f.name] != other.get(f.name)]


class BetaHead(nn.Module):
    """hidden -> Beta concentrations of the two goal coordinates: ``1 + softplus``
    (unimodal, starts near uniform) or, with ``free``, ``exp`` of a zero-initialised
    layer (starts exactly uniform; below 1 is U-shaped), log-concentrations clamped to
    [-3, 3].

    Args:
        hidden: width of the input features.
        free: use the free (``exp``) parameterisation instead of ``1 + softplus``.

    Examples:
        >>> c1, c0 = BetaHead(8, free=True)(torch.randn(3, 8))
        >>> c1.shape, bool((c1 == 1).all() and (c0 == 1).all())  # uniform at the start
        (torch.Size([3, 2]), True)
    """

    def __init__(self, hidden: int, free: bool = False):
        super().__init__()
        self.free = free
        self.linear = nn.Linear(hidden, 4)
        if free:
            nn.init.zeros_(self.linear.weight)
            nn.init.zeros_(self.linear.bias)
        else:
            nn.init.normal_(self.linear.weight, std=0.01)
            nn.init.constant_(self.linear.bias, -2.0)  # 1 + softplus(-2) = 1.13: near uniform

    def forward(self, h: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        z = self.linear(h)
        c = z.clamp(-3.0, 3.0).exp() if self.free else 1.0 + F.softplus(z)
        return c[..., :2], c[..., 2:]


class SigmoidGaussianHead(nn.Module):
    """hidden -> loc and scale of the Gaussian under SemExp's sigmoid goal; the log std
    is one learned parameter per coordinate, as SemExp's DiagGaussian.

    Args:
        hidden: width of the input features.

    Examples:
        >>> loc, scale = SigmoidGaussianHead(8)(torch.randn(3, 8))
        >>> loc.shape, scale.tolist()[0]  # the std starts at 1
        (torch.Size([3, 2]), [1.0, 1.0])
    """

    def __init__(self, hidden: int):
        super().__init__()
        self.linear = _small_init(nn.Linear(hidden, 2))
        self.log_std = nn.Parameter(torch.zeros(2))

    def forward(self, h: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        loc = self.linear(h)
        return loc, self.log_std.exp().expand_as(loc)


class FrontierHead(nn.Module):
    """(hidden, per-slot features) -> one logit per frontier slot.

    Args:
        hidden: width of the trunk features; each slot has ``NUM_FRONTIER_FEATURES``
            features of its own.

    Examples:
        >>> head = FrontierHead(8)
        >>> head(torch.randn(2, 8), torch.randn(2, 5, NUM_FRONTIER_FEATURES)).shape
        torch.Size([2, 5])
    """

    def __init__(self, hidden: int):
        super().__init__()
        self.score = nn.Sequential(nn.Linear(hidden + NUM_FRONTIER_FEATURES, 64), nn.ReLU(),
                                   nn.Linear(64, 1))

    def forward(self, h: torch.Tensor, feats: torch.Tensor) -> torch.Tensor:
        h = h.unsqueeze(-2).expand(*feats.shape[:-1], h.shape[-1])
        return self.score(torch.cat([h, feats], -1)).squeeze(-1)


def _small_init(linear: nn.Linear) -> nn.Linear:
    nn.init.normal_(linear.weight, std=0.01)
    nn.init.zeros_(linear.bias)
    return linear


def _actor(spec: PolicySpec) -> ProbabilisticActor:
    h, out = spec.hidden, [spec.action_key]
    if spec.action == "continuous":
        if spec.goal_distribution == "sigmoid_gaussian":
            module, params, dist = (SigmoidGaussianHead(h), ["loc", "scale"],
                                    IndependentSigmoidGaussian)
        else:
            module, params, dist = (BetaHead(h, free=spec.goal_distribution == "beta_free"),
                                    ["concentration1", "concentration0"], IndependentBeta)
        head = TensorDictModule(module, in_keys=[keys.HIDDEN], out_keys=params)
        return ProbabilisticActor(head, in_keys=params, out_keys=out,
                                  distribution_class=dist, return_log_prob=True)
    if spec.action == "discrete":
        head = TensorDictModule(_small_init(nn.Linear(h, spec.num_choices)),
                                in_keys=[keys.HIDDEN], out_keys=["logits"])
        return ProbabilisticActor(head, in_keys=["logits"], out_keys=out,
                                  distribution_class=D.Categorical, return_log_prob=True)
    head = TensorDictModule(FrontierHead(h), in_keys=[keys.HIDDEN, keys.FRONTIER_FEATURES],
                            out_keys=["logits"])
    return ProbabilisticActor(head, in_keys={"logits": "logits", "mask": keys.FRONTIER_MASK},
                              out_keys=out, distribution_class=MaskedCategorical,
                              return_log_prob=True)


class ActorCritic(nn.Module):
    """Trunk, actor and critic of one :class:`PolicySpec`; see the module doc.

    Args:
        spec: the architecture.
        weights: a local file of pretrained backbone weights (see ``backbones``); None
            keeps the backbone's random initialisation.

    Examples:
        >>> from tensordict import TensorDict
        >>> ac = ActorCritic(PolicySpec(obs="compressed", action="continuous", network="semexp",
        ...                             pool=1))
        >>> td = TensorDict({"map_rgb": torch.zeros(3, 3, 240, 240, dtype=torch.uint8),
        ...                  "orientation": torch.zeros(3, dtype=torch.long),
        ...                  "goal_category": torch.zeros(3, dtype=torch.long)}, [3])
        >>> out = ac.policy(td)
        >>> out["goal"].shape, bool(((out["goal"] > 0) & (out["goal"] < 1)).all())
        (torch.Size([3, 2]), True)
    """

    def __init__(self, spec: PolicySpec, weights: str | None = None):
        super().__init__()
        self.spec = spec
        obs_key, channels = OBSERVATIONS[spec.obs]
        vit = dict(patches_per_side=spec.patches_per_side, vit_layers=spec.vit_layers,
                   vit_heads=spec.vit_heads, vit_width=spec.vit_width, vit_mlp=spec.vit_mlp)
        encoder = MapEncoder(spec.network, channels, spec.map_size, spec.pool, spec.hidden,
                             weights, **(vit if spec.network == "vit" else {}))
        self.trunk = TensorDictModule(encoder, in_keys=[obs_key, keys.ORIENTATION,
                                                        keys.GOAL_CATEGORY],
                                      out_keys=[keys.HIDDEN])
        self.actor = _actor(spec)
        self.critic = ValueOperator(_small_init(nn.Linear(spec.hidden, 1)),
                                    in_keys=[keys.HIDDEN])
        self.policy = TensorDictSequential(self.trunk, self.actor)

    def get_policy_operator(self) -> ProbabilisticTensorDictSequential:
        """Return trunk then actor as one probabilistic module: the policy a stock TorchRL
        ``Collector`` or ``ClipPPOLoss(actor_network=...)`` takes (as
        ``ActorValueOperator.get_policy_operator`` builds it)."""
        return ProbabilisticTensorDictSequential(self.trunk, *self.actor.module)

    def get_value_operator(self) -> TensorDictSequential:
        """Return trunk then critic (-> ``state_value``): the value network a stock ``GAE``
        or ``ClipPPOLoss(critic_network=...)`` takes. The trunk is shared with the policy
        operator, so one optimizer over ``parameters()`` trains both. Give ``GAE``
        ``deactivate_vmap=True``: vmap cannot run ResNet-18's BatchNorm."""
        return TensorDictSequential(self.trunk, self.critic)

    @property
    def log_prob_key(self) -> str:
        return f"{self.spec.action_key}_log_prob"

    def act(self, td: TensorDictBase, sample: bool = True) -> TensorDictBase:
        """Write the action for ``td`` without gradients: sampled, or the distribution's
        deterministic value (mean / most likely candidate)."""
        kind = ExplorationType.RANDOM if sample else ExplorationType.DETERMINISTIC
        with torch.no_grad(), set_exploration_type(kind):
            return self.policy(td)

