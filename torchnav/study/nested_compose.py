"""Compose a recipe's config from inside a running hydra app (``recipes/study.py``).

:func:`~torchnav.recipe_config.compose_config` initialises hydra's global state, which a
running app already holds; this sets the app's state aside while composing.
"""

from __future__ import annotations

from collections.abc import Sequence

from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig

from torchnav.recipe_config import compose_config


def nested_config(recipe: str, overrides: Sequence[str]) -> DictConfig:
    """Return :func:`compose_config` (``recipe``, ``overrides``), inside a hydra app or not."""
    gh = GlobalHydra.instance()
    saved = gh.hydra
    gh.clear()
    try:
        return compose_config(recipe, overrides)
    finally:
        gh.clear()
        if saved is not None:
            gh.initialize(saved)
