"""Gymnasium view: registered id, gymnasium's own checker, determinism."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import torchnav  # noqa: F401  (registers the env)


def test_gymnasium_checker_passes():
    env = gymnasium.make("torchnav/ObjectNav-v0")
    check_env(env.unwrapped, skip_render_check=False)


def test_reset_is_deterministic_and_actions_validated():
    env = gymnasium.make("torchnav/ObjectNav-v0").unwrapped
    a, _ = env.reset(seed=3)
    b, _ = env.reset(seed=3)
    assert np.array_equal(a["rgb"], b["rgb"]) and np.array_equal(a["pose"], b["pose"])
    obs, reward, term, trunc, info = env.step(1)
    assert env.observation_space.contains(obs) and isinstance(reward, float)
    assert set(info) >= {"distance_to_goal", "success", "path_length", "episode_id"}
    with pytest.raises(ValueError, match="action"):
        env.step(7)
