"""What a hydra config names, as objects: the policy's network and the navigation chain.

Shared by ``recipes/train_ppo.py`` (the trainer) and ``recipes/evaluate.py``.

>>> from omegaconf import OmegaConf
>>> cfg = OmegaConf.create({"obs": {"name": "standard"}, "action": {"name": "discrete",
...     "candidates": [[0.1, 0.1], [0.9, 0.9]]}, "network": {"name": "semexp", "pool": 1},
...     "mapping": {"map_size": 240}})
>>> spec = policy_spec(cfg)
>>> spec.action, spec.num_choices, spec.candidates[1]
('discrete', 2, (0.9, 0.9))
"""

from __future__ import annotations

from omegaconf import DictConfig, OmegaConf

from torchnav.policy.actor_critic import PolicySpec


def policy_spec(cfg: DictConfig) -> PolicySpec:
    """Return the network :class:`PolicySpec` a training / evaluation config names."""
    net, act = cfg.network, cfg.action
    vit = {k: net[k] for k in ("patches_per_side", "vit_layers", "vit_heads", "vit_width",
                               "vit_mlp") if k in net}
    extra = {"candidates": act.candidates} if "candidates" in act else {}
    return PolicySpec(obs=cfg.obs.name, action=act.name,
                      goal_distribution=act.get("goal_distribution", "beta"), network=net.name,
                      map_size=cfg.mapping.map_size, pool=net.pool,
                      num_frontiers=act.get("num_frontiers", 8), **extra, **vit)


def navigation_options(cfg: DictConfig, macro_steps: int, max_steps: int,
                       enhance: DictConfig | None = None) -> dict:
    """Return the navigation_env keyword arguments of ``cfg``'s stages.

    ``enhance`` holds the test-time strategies' flags (``untrap``, ``dynamic_goal``,
    ``remapping``); default ``cfg.enhance``.
    """
    e = cfg.enhance if enhance is None else enhance
    return dict(detector=cfg.detector.name,
                detector_options=OmegaConf.to_container(cfg.detector.options),
                augment=cfg.mapping.augment, untrap=e.untrap,
                dynamic_goal=e.dynamic_goal, remapping=e.remapping,
                macro_steps=macro_steps, max_steps=max_steps, seed=cfg.seed)
