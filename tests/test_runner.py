"""torchnav.eval.runner: each episode is run once, spare envs idle at the end of a run."""

import pytest

from torchnav.eval.runner import run_episodes
from torchnav.nav.oracle import GeodesicOracle
from torchnav.sim.env import ObjectNavEnv


class CountingEnv(ObjectNavEnv):
    """Counts the low-level steps its live envs take."""

    live_steps = 0

    def _step(self, tensordict):
        before = int(self.steps.sum())
        out = super()._step(tensordict)
        self.live_steps += int(self.steps.sum()) - before
        return out


@pytest.mark.parametrize("num_envs, num_episodes", [(4, 6), (4, 2)])
def test_spare_envs_idle_instead_of_rerunning_an_episode(store, num_envs, num_episodes):
    alone = CountingEnv("val_mini", num_envs=1, store=store, max_steps=60)
    one = run_episodes(alone, GeodesicOracle(alone), num_episodes, progress=False)
    env = CountingEnv("val_mini", num_envs=num_envs, store=store, max_steps=60)
    recs = run_episodes(env, GeodesicOracle(env), num_episodes, progress=False)
    assert [r.as_row() for r in recs] == [r.as_row() for r in one]
    assert [r.episode_index for r in recs] == sorted(alone.source.order[:num_episodes])
    # no env ran a copy of an episode: every live step belongs to a recorded one
    assert env.live_steps == alone.live_steps == sum(r.num_steps for r in recs)


def test_record_row_says_whether_the_goal_was_seen_and_its_region_reached():
    import torch

    from torchnav.eval.runner import EpisodeRecord

    def row(distance, success, stopped, seen):
        d = torch.tensor(distance)
        path = torch.arange(len(distance), dtype=torch.float32) * 0.25
        return EpisodeRecord(0, "0", "tn2-s000003-f1-A", "chair", distance[0], success, d,
                             path, stopped=stopped, goal_seen=seen).as_row()

    passed = row([1.0, 0.0, 0.25, 0.5], False, True, True)  # walked through, stopped past it
    assert passed["failure"] == "wrong_object" and passed["goal_seen"] and passed["reached"]
    short = row([1.0, 0.5, 0.25], False, False, True)
    assert (short["failure"], short["reached"]) == ("seen_not_reached", False)
    assert row([1.0, 0.75], False, False, None)["goal_seen"] is None  # a chain without a map
