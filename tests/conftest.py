"""Shared fixtures: scene data is cached once per test session."""

import pytest
import torch

from torchnav.sim.scene_store import SceneStore

torch.set_num_threads(2)


@pytest.fixture(scope="session")
def store() -> SceneStore:
    return SceneStore()
