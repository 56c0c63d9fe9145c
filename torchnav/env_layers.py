"""Walk a chain of envs: ``TransformedEnv`` over ``MacroStep`` over ``TransformedEnv`` ...

>>> from torchrl.envs import TransformedEnv, StepCounter
>>> from torchnav.sim.env import ObjectNavEnv
>>> env = TransformedEnv(ObjectNavEnv("val_mini"), StepCounter())
>>> [type(e).__name__ for e in env_layers(env)]
['TransformedEnv', 'ObjectNavEnv']
>>> [type(t).__name__ for t in transforms_of(env, StepCounter)]
['StepCounter']
"""

from __future__ import annotations

from collections.abc import Iterator

from torchrl.envs import Compose, EnvBase, Transform, TransformedEnv


def env_layers(env: EnvBase) -> Iterator[EnvBase]:
    """Yield ``env``, then each env it wraps (a TransformedEnv's ``base_env``, a wrapper
    env's ``env`` attribute such as MacroStep's), outermost first."""
    while env is not None:
        yield env
        env = env.base_env if isinstance(env, TransformedEnv) else getattr(env, "env", None)


def transforms_of(env: EnvBase, kind: type[Transform]) -> list[Transform]:
    """Return the transforms of type ``kind`` in every layer of ``env``, outermost first."""
    found = []
    for layer in env_layers(env):
        chain = getattr(layer, "transform", None)
        items = list(chain) if isinstance(chain, Compose) else [chain]
        found += [t for t in items if isinstance(t, kind)]
    return found
