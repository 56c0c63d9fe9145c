"""ObjectNavEnv: specs, motion and collisions, stairs, resets, limits, bad input."""

import math

import numpy as np
import pytest
import torch
from torchrl.envs import TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchnav import keys
from torchnav.categories import category_id
from torchnav.sim.env import FORWARD, LEFT, RIGHT, STOP, ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.episodes import Episode
from torchnav.sim.house import scene_id
from torchnav.sim.render_rgbd import RenderRGBD


def _env(store, episodes, **kw):
    src = EpisodeSource("val_mini", store, episodes=episodes)
    return ObjectNavEnv(num_envs=len(episodes), source=src, **kw)


def _ep(x, y, yaw, sid="tn2-s000003-f1-A", z=0.0, cat="toilet"):
    return Episode("t", sid, (x, y, z), yaw, cat, 0, 1.0)




def _step(env, td, action):
    td.set(keys.ACTION, torch.as_tensor(action).view(env.batch_size))
    return env.step(td)["next"]


def _free_spot(store, sid, clearance=1.0):
    """A navigable cell with ``clearance`` m of navigable floor toward +x."""
    g = store.scene(sid).grid
    nav = g.navigable[0]
    steps = int(clearance / g.resolution) + 1
    ok = nav.copy()
    for k in range(1, steps + 1):
        ok[:, :-k] &= nav[:, k:]
    jj, ii = np.nonzero(ok)
    return g.origin[0] + (ii[0] + 0.5) * g.resolution, g.origin[1] + (jj[0] + 0.5) * g.resolution


def test_specs_pass(store):
    check_env_specs(ObjectNavEnv("val_mini", num_envs=2, store=store))
    check_env_specs(TransformedEnv(ObjectNavEnv("val_mini", num_envs=2, store=store),
                                   RenderRGBD()))


def test_forward_and_turns(store):
    x, y = _free_spot(store, "tn2-s000003-f1-A")
    env = _env(store, [_ep(x, y, 0.0)])
    td = env.reset()
    td = _step(env, td, FORWARD)
    assert td[keys.POSE][0, 0].item() == pytest.approx(x + 0.25, abs=1e-5)
    assert td[keys.PATH_LENGTH].item() == pytest.approx(0.25, abs=1e-5)
    td = _step(env, td, LEFT)
    assert td[keys.POSE][0, 2].item() == pytest.approx(math.radians(30), abs=1e-5)
    td = _step(env, td, RIGHT)
    td = _step(env, td, RIGHT)
    assert td[keys.POSE][0, 2].item() == pytest.approx(-math.radians(30), abs=1e-5)
    assert td[keys.EPISODE_STEPS].item() == 4 and not td["done"].any()


def test_wall_blocks_without_sliding_and_slides_with_it(store):
    sid = "tn2-s000003-f1-A"
    g = store.scene(sid).grid
    # walk toward -y from a free cell until blocked: the agent must stop at the wall
    x, y = _free_spot(store, sid)
    env = _env(store, [_ep(x, y, -math.pi / 2)])
    td = env.reset()
    for _ in range(80):
        td = _step(env, td, FORWARD)
    assert td[keys.COLLIDED].item()
    xs, ys = td[keys.POSE][0, :2].tolist()
    row, col = g.cell_of(xs, ys)
    assert g.navigable[0, row, col]
    assert td[keys.PATH_LENGTH].item() == pytest.approx(0.25 * round(
        td[keys.PATH_LENGTH].item() / 0.25), abs=1e-4)
    # facing the wall at 30 degrees off its normal: blocked without sliding, slides with it
    yaw = -math.pi / 2 + math.radians(30)
    for sliding, moves in ((False, False), (True, True)):
        env = _env(store, [_ep(xs, ys, yaw)], sliding=sliding)
        td = _step(env, env.reset(), FORWARD)
        moved = td[keys.POSE][0, :2] - torch.tensor([xs, ys])
        assert bool(moved.norm() > 1e-6) == moves
        if moves:
            assert abs(moved[1].item()) < 1e-6 and td[keys.PATH_LENGTH].item() > 0


def test_agent_climbs_the_stairs(store):
    sid = scene_id(4, 2)  # toilets on both storeys
    house = store.scene(sid).house
    x0, y0, x1, y1 = house.holes[0]
    env = _env(store, [Episode("s", sid, (x0 - 0.3, (y0 + y1) / 2, 0.0), 0.0, "toilet", 0, 1.0)])
    td = env.reset()
    heights = [td[keys.FLOOR_HEIGHT].item()]
    for _ in range(24):
        td = _step(env, td, FORWARD)
        heights.append(td[keys.FLOOR_HEIGHT].item())
    assert heights[0] == 0.0 and heights[-1] == pytest.approx(3.0)
    assert all(b >= a for a, b in zip(heights, heights[1:], strict=False))
    assert max(b - a for a, b in zip(heights, heights[1:], strict=False)) <= 0.2 + 1e-6
    assert td[keys.STOREY].item() == 1
    assert np.isfinite(td[keys.DISTANCE_TO_GOAL].item())  # the goal is still reachable


def test_a_step_onto_the_upper_storey_must_be_navigable_there(store):
    """Train house 201: cell (20, 61) of the stairs is navigable on storey 0 but, at 1.69 m
    (above the 1.5 m storey split), it belongs to storey 1, where it is not navigable. A
    forward move from (20, 56) onto it is blocked; it used to land the agent on storey 1
    off the navigable grid, where the distance to the goal is inf (a held-out episode
    crashed the metrics on it)."""
    sid = scene_id(201, 2)
    g = store.scene(sid).grid
    assert g.navigable[0, 20, 61] and not g.navigable[1, 20, 61]
    assert g.height[0, 20, 56] == 1.5 and g.height[0, 20, 61] > 1.5
    x = g.origin[0] + 56.5 * g.resolution
    y = g.origin[1] + 20.5 * g.resolution
    cat = next(c for c in ("chair", "couch", "toilet", "potted plant", "tv", "bed")
               if category_id(c) in store.scene(sid).house.categories_on_storey(0))
    env = _env(store, [Episode("s", sid, (x, y, 1.5), 0.0, cat, 0, 1.0)])
    td = _step(env, env.reset(), FORWARD)
    assert td[keys.COLLIDED].item() and td[keys.STOREY].item() == 0
    assert td[keys.POSE][0, 0].item() == pytest.approx(x)
    assert math.isfinite(td[keys.DISTANCE_TO_GOAL].item())


def test_stop_success_and_step_limit(store):
    env = ObjectNavEnv("val_mini", num_envs=2, store=store, max_steps=3)
    td = env.reset()
    td = _step(env, td, [STOP, LEFT])
    assert td["done"].view(-1).tolist() == [True, False]
    assert td["terminated"].view(-1).tolist() == [True, False]
    assert not td[keys.SUCCESS][0]  # val episodes start >= 1.5 m from the region
    pose0 = td[keys.POSE][0].clone()
    td = _step(env, td, [FORWARD, LEFT])
    td = _step(env, td, [LEFT, LEFT])
    assert td["truncated"].view(-1).tolist() == [False, True]
    # a finished env ignores actions and keeps its final state until reset
    assert td[keys.EPISODE_STEPS].tolist() == [1, 3]
    assert torch.equal(td[keys.POSE][0], pose0) and td["terminated"][0].item()


def test_partial_reset_and_episode_order(store):
    env = ObjectNavEnv("val_mini", num_envs=2, store=store)
    order = env.source.order  # house by house in turn
    assert len({env.source.episodes[i].scene_id for i in order[:3]}) == 3
    td = env.reset()
    assert td[keys.EPISODE_INDEX].tolist() == list(order[:2])
    td = _step(env, td, [LEFT, FORWARD])
    pose1 = td[keys.POSE][1].clone()
    mask = torch.tensor([[True], [False]])
    td = env.reset(td.clone().set("_reset", mask))
    assert td[keys.EPISODE_INDEX].tolist() == [order[2], order[1]]
    assert td[keys.EPISODE_STEPS].tolist() == [0, 1]
    assert torch.equal(td[keys.POSE][1], pose1)
    start = env.source.episodes[order[2]].start_position
    assert td[keys.POSE][0, :2].tolist() == pytest.approx(list(start[:2]), abs=1e-5)


def test_pose_noise(store):
    env = ObjectNavEnv("val_mini", num_envs=64, store=store, pose_noise_std=(0.1, 0.05))
    td = env.reset()
    err = td[keys.POSE] - env.pose_true
    assert 0.07 < err[:, :2].std().item() < 0.13 and 0.03 < err[:, 2].std().item() < 0.07


def test_bad_input(store):
    env = ObjectNavEnv("val_mini", num_envs=1, store=store)
    td = env.reset()
    with pytest.raises(ValueError, match="action"):
        _step(env, td, [4])
    with pytest.raises(ValueError, match="split"):
        ObjectNavEnv("test_unseen")
    with pytest.raises(ValueError, match="object_category"):
        store.goal_field(scene_id(4, 2), goal=0, storey=0)  # that storey has no chair
    with pytest.raises(ValueError, match="num_envs"):
        ObjectNavEnv("val_mini", num_envs=0, store=store)


def test_bad_episode_starts_and_actions(store):
    with pytest.raises(ValueError, match="start_position"):
        _env(store, [_ep(500.0, 500.0, 0.0)]).reset()
    ep = next(e for e in EpisodeSource("multifloor_val", store).episodes if e.floor_id == 1)
    wrong_z = Episode(ep.episode_id, ep.scene_id, (*ep.start_position[:2], 0.0), 0.0,
                      ep.object_category, 1, ep.geodesic_distance)
    with pytest.raises(ValueError, match="floor_id=1"):
        _env(store, [wrong_z]).reset()
    env = ObjectNavEnv("val_mini", num_envs=1, store=store)
    td = env.reset()
    with pytest.raises(ValueError, match="integers"):
        env.step(td.set(keys.ACTION, torch.tensor([0.7])))
    with pytest.raises(ValueError, match="store"):
        ObjectNavEnv(source=EpisodeSource("val_mini", store), store=type(store)())


def test_move_to_device_keeps_state(store):
    env = ObjectNavEnv("val_mini", num_envs=2, store=store)
    td = env.reset()
    env = env.to("cpu")
    td = _step(env, td, [FORWARD, LEFT])
    assert td[keys.EPISODE_STEPS].tolist() == [1, 1]
    assert env.field.device == env.pose_true.device == env.scene_batch.box.device


def test_a_sampled_source_is_used_though_it_holds_no_episodes(store):
    src = EpisodeSource("train", store, sample=True)
    assert len(src) == 0  # falsy: the env once fell back to val_mini here
    env = ObjectNavEnv(num_envs=1, source=src)
    env.reset()
    assert env.source is src and env.episodes[0].scene_id in src.scenes


def test_reward_is_the_geodesic_progress_as_in_the_gymnasium_view(store):
    """The TorchRL env and the gymnasium view agree on their default reward."""
    import gymnasium

    from torchnav.nav.oracle import GeodesicOracle

    env = ObjectNavEnv("val_mini", store=store)
    oracle = GeodesicOracle(env)
    td = env.reset()
    rewards, gains, actions = [], [], []
    for _ in range(20):
        td = oracle(td)
        actions.append(int(td[keys.ACTION]))
        out = env.step(td)
        rewards.append(float(out["next", "reward"]))
        gains.append(float(td[keys.DISTANCE_TO_GOAL] - out["next", keys.DISTANCE_TO_GOAL]))
        td = env.step_mdp(out)
    assert rewards == pytest.approx(gains) and sum(rewards) > 1.0  # the oracle gains ground
    gym_env = gymnasium.make("torchnav/ObjectNav-v0").unwrapped
    gym_env.reset(seed=0)
    gym_rewards = [gym_env.step(a)[1] for a in actions]
    assert gym_rewards == pytest.approx(rewards, abs=1e-5)
