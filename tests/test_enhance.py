"""Test-time enhancements on constructed situations."""

import math

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import Compose, TransformedEnv

from torchnav import keys
from torchnav.enhance.dynamic_goal import DynamicGoalSelection
from torchnav.enhance.remapping_mask import RemappingMask
from torchnav.enhance.untrap_helper import UntrapHelper
from torchnav.map_channels import EXPLORED
from torchnav.perception.semantic_map import SemanticMap
from torchnav.sim.env import FORWARD, LEFT, RIGHT, ObjectNavEnv
from torchnav.sim.episode_source import EpisodeSource
from torchnav.sim.episodes import Episode
from torchnav.sim.render_rgbd import RenderRGBD


def _closet_episode(store) -> Episode:
    """An episode that starts at the back of a dead-end closet, facing its back wall."""
    from torchnav.sim.episode_source import episode_problem
    for seed in range(100000, 100030):
        sid = f"tn2-s{seed}-f1-A"
        data = store.scene(sid)
        for room in data.house.rooms:
            if room.kind != "closet" or room.storey != 0:
                continue
            x0, y0, x1, y1 = room.rect
            doors = [d for d in data.house.doors if data.house.rooms.index(room) in d.rooms]
            if len(doors) != 1:
                continue
            dx, dy = doors[0].center
            # the back wall is the room side farthest from the door
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            if doors[0].axis == "x":  # door in a wall along x: closet runs along y
                back_y = y0 + 0.35 if dy > cy else y1 - 0.35
                x, y, yaw = cx, back_y, -math.pi / 2 if dy > cy else math.pi / 2
            else:
                back_x = x0 + 0.35 if dx > cx else x1 - 0.35
                x, y, yaw = back_x, cy, math.pi if dx > cx else 0.0
            for goal in ("chair", "couch", "toilet", "bed", "tv", "potted plant"):
                ep = Episode("closet", sid, (x, y, 0.0), yaw, goal, 0, 5.0)
                if episode_problem(store, ep) is None:
                    return ep
    raise AssertionError("no closet found")


def _wedged_run(store, untrap: bool, steps: int = 60) -> float:
    """Always push forward (a planner that keeps aiming into the wall)."""
    ep = _closet_episode(store)
    src = EpisodeSource("val_mini", store, episodes=[ep])
    base = ObjectNavEnv(source=src, store=store, max_steps=steps + 5)
    env = TransformedEnv(base, UntrapHelper(block_threshold=3)) if untrap else base
    td = env.reset()
    for _ in range(steps):
        td = env.step(td.set(keys.ACTION, torch.tensor([FORWARD])))["next"]
    return float(td[keys.PATH_LENGTH][0])


def test_untrap_helper_gets_a_wedged_agent_out_of_a_closet(store):
    assert _wedged_run(store, untrap=False) < 0.3  # stuck against the back wall
    assert _wedged_run(store, untrap=True) > 1.0  # turns away and leaves


def test_untrap_turns_alternate_between_trap_events():
    helper = UntrapHelper(block_threshold=1)
    turns = []
    pose = torch.zeros(1, 3)
    for k in range(6):
        td = TensorDict({keys.POSE: pose.clone(), keys.ACTION: torch.tensor([FORWARD])}, [1])
        out = helper.inv(td)
        executed = out[keys.ACTION].clone()
        helper.last_action = executed
        if executed.item() == FORWARD and k in (2, 4):
            pose = pose + torch.tensor([[0.25, 0.0, 0.0]])  # this forward got through
        turns.append(executed.item())
    assert LEFT in turns and RIGHT in turns


def test_dynamic_goal_switches_after_patience_when_unreachable():
    dgs = DynamicGoalSelection(patience=3)
    first = TensorDict({keys.GOAL_WORLD: torch.tensor([[1.0, 1.0]]),
                        keys.GOAL_DISTANCE: torch.tensor([math.inf])}, [1])
    dgs.inv(first)
    held = []
    for _ in range(4):
        td = TensorDict({keys.GOAL_WORLD: torch.tensor([[9.0, 9.0]]),
                         keys.GOAL_DISTANCE: torch.tensor([math.inf])}, [1])
        held.append(dgs.inv(td)[keys.GOAL_WORLD][0, 0].item())
    assert held == [1.0, 1.0, 9.0, 9.0]  # two unreachable steps kept it, the third switched


def test_dynamic_goal_rejects_bad_patience():
    with pytest.raises(ValueError, match="patience"):
        DynamicGoalSelection(patience=0)


def _remap_env(store, split):
    base = ObjectNavEnv(split, store=store)
    return base, TransformedEnv(base, Compose(RenderRGBD(), RemappingMask(patience=3),
                                              SemanticMap(semantic_key=keys.SEMANTIC_GT)))


def test_remapping_mask_clears_the_map_after_steps_on_stairs(store):
    base, env = _remap_env(store, "multifloor_val")
    td = env.reset()
    assert td[keys.LOCAL_MAP][0, 1].sum() > 0
    base.floor_z += 0.5  # the agent now stands half a storey up: a stair region
    cleared, explored = [], []
    for _ in range(4):
        td = env.step(td.set(keys.ACTION, torch.tensor([LEFT])))["next"]
        cleared.append(bool(td[keys.MAP_CLEARED][0]))
        explored.append((int(td[keys.LOCAL_MAP][0, EXPLORED].sum()),
                         float(td[keys.EXPLORED_AREA][0])))
    assert cleared == [False, False, True, False]  # fires once, then the new floor holds
    # the map read the key: empty at the step it fired, refilled by the next frame
    assert explored[1][0] > 0 and explored[2] == (0, 0.0) and explored[3][0] > 0


def test_remapping_mask_never_fires_on_flat_floor(store):
    _, env = _remap_env(store, "val_mini")
    td = env.reset()
    for k in range(20):
        td = env.step(td.set(keys.ACTION, torch.tensor([FORWARD if k % 3 else LEFT])))["next"]
        assert not td[keys.MAP_CLEARED].any()
