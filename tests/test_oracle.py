"""The oracle solves val_mini: episodes are solvable and metrics agree with geometry."""

from torchnav.eval.metrics import episode_metrics, summarize
from torchnav.eval.runner import run_episodes, traces
from torchnav.nav.oracle import GeodesicOracle
from torchnav.sim.env import ObjectNavEnv


def test_oracle_on_val_mini(store):
    env = ObjectNavEnv("val_mini", num_envs=8, store=store)
    records = run_episodes(env, GeodesicOracle(env), len(env.source), progress=False)
    assert [r.episode_index for r in records] == list(range(len(env.source)))
    per = episode_metrics(traces(records))
    m = summarize(per)
    assert m["SR"] >= 0.99 and m["SPL"] >= 0.9
    assert m["DTS"] == 0.0
    # path length is never shorter than the geodesic distance it covered
    for r in records:
        assert r.path_length[-1] >= r.geodesic_distance - r.distance[-1] - 0.05


def test_runner_refuses_more_episodes_than_the_split_has(store):
    import pytest

    env = ObjectNavEnv("val_mini", num_envs=2, store=store)
    with pytest.raises(ValueError, match="num_episodes"):
        run_episodes(env, GeodesicOracle(env), len(env.source) + 1, progress=False)
