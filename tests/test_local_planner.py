"""LocalPlanner: exact distance fields, lazy replanning matches replanning every step."""

import heapq
import math

import numpy as np
import pytest
import torch
from torchrl.envs import Compose, TransformedEnv

from torchnav import keys
from torchnav.categories import GOAL_CATEGORIES
from torchnav.map_channels import category_channel
from torchnav.nav.dilation import disk_dilation
from torchnav.nav.grid_distance import _dijkstra_batch, distance_fields
from torchnav.nav.local_planner import LocalPlanner
from torchnav.perception.semantic_map import SemanticMap
from torchnav.sim.env import ObjectNavEnv
from torchnav.sim.render_rgbd import RenderRGBD


def reference_field(trav: np.ndarray, goal: np.ndarray, limit: float = math.inf) -> np.ndarray:
    """Plain heapq Dijkstra with the same moves (no corner cutting), in float64 cells;
    cells beyond ``limit`` stay inf."""
    m = trav.shape[0]
    trav = trav | goal
    dist = np.full(trav.shape, np.inf)
    heap = [(0.0, r, c) for r, c in zip(*np.nonzero(goal), strict=True)]
    for _, r, c in heap:
        dist[r, c] = 0.0
    heapq.heapify(heap)
    while heap:
        d, r, c = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= rr < m and 0 <= cc < m) or not trav[rr, cc]:
                    continue
                if not (trav[r + dr, c] and trav[r, c + dc]):
                    continue
                nd = d + math.hypot(dr, dc)
                if nd < dist[rr, cc] and nd <= limit:
                    dist[rr, cc] = nd
                    heapq.heappush(heap, (nd, rr, cc))
    return dist


def test_distance_fields_equal_a_reference_dijkstra():
    gen = torch.Generator().manual_seed(0)
    trav = torch.rand(3, 30, 30, generator=gen) > 0.25
    goal = torch.zeros(3, 30, 30, dtype=torch.bool)
    goal[0, 3, 4] = goal[1, 20, 25] = goal[1, 2, 2] = True  # grid 2 has no goal
    field = distance_fields(trav, goal, resolution=1.0).double().numpy()
    for i in range(3):
        ref = reference_field(trav[i].numpy(), goal[i].numpy())
        assert np.array_equal(np.isinf(field[i]), np.isinf(ref))
        ok = np.isfinite(ref)
        np.testing.assert_allclose(field[i][ok], ref[ok], atol=1e-4)
    assert np.isinf(field[2]).all()


def test_bucket_search_equals_a_heap_dijkstra_bit_for_bit():
    # the numba search settles a unit-wide distance bucket at a time: its float64
    # fields must be the heap's exactly (open and cluttered grids, many goals, limits)
    gen = torch.Generator().manual_seed(2)
    n, m = 6, 40
    trav = torch.rand(n, m, m, generator=gen) > torch.tensor([0.0, 0.1, 0.3, 0.4, 0.2, 0.35]
                                                              )[:, None, None]
    goal = torch.rand(n, m, m, generator=gen) > 0.995
    goal[0] = False
    goal[0, 5, 7] = True
    limit = np.array([np.inf, np.inf, 25.0, np.inf, 9.5, 17.0])
    out = np.empty((n, m * m))
    _dijkstra_batch((trav | goal).numpy(), goal.numpy(), limit, out)
    for i in range(n):
        ref = reference_field(trav[i].numpy(), goal[i].numpy(), limit[i])
        assert np.isfinite(ref).sum() > 100, i
        assert np.array_equal(out[i].reshape(m, m), ref), i


def test_limited_distance_fields_are_exact_up_to_the_limit():
    gen = torch.Generator().manual_seed(1)
    trav = torch.rand(2, 30, 30, generator=gen) > 0.25
    goal = torch.zeros(2, 30, 30, dtype=torch.bool)
    goal[0, 3, 4] = goal[1, 20, 25] = True
    full = distance_fields(trav, goal, resolution=1.0)
    limit = torch.tensor([6.0, 12.0])
    part = distance_fields(trav, goal, resolution=1.0, limit=limit)
    for i in range(2):
        near = full[i] <= limit[i]
        assert near.sum() > 10 and (~near & full[i].isfinite()).sum() > 10
        assert torch.equal(part[i][near], full[i][near])
        assert part[i][~near].isinf().all()
    with pytest.raises(ValueError, match="limit"):
        distance_fields(trav, goal, limit=torch.ones(3))


def test_distance_fields_reject_bad_shapes():
    with pytest.raises(ValueError, match="traversable"):
        grid = torch.ones(2, 4, 5, dtype=torch.bool)
        distance_fields(grid, grid)


def test_disk_dilation_of_a_uint8_map_channel_is_that_of_its_bool_mask():
    gen = torch.Generator().manual_seed(3)
    channel = (torch.rand(2, 30, 30, generator=gen) > 0.9).to(torch.uint8) * 3  # nonzero: set
    for r in (0, 1, 3, 10):
        got = disk_dilation(channel, r)
        assert got.dtype == torch.bool and torch.equal(got, disk_dilation(channel > 0, r))


def test_disk_dilation_with_all_rectangles_is_the_exact_disk():
    for r in (1, 3, 7):
        m = torch.zeros(1, 21, 21, dtype=torch.bool)
        m[0, 10, 10] = True
        k = torch.arange(-r, r + 1)
        disk = (k[:, None] ** 2 + k[None, :] ** 2) <= r * r + r
        out = disk_dilation(m, r, rectangles=r + 1)[0]
        assert torch.equal(out[10 - r:11 + r, 10 - r:11 + r], disk)
        assert int(out.sum()) == int(disk.sum())


def _goal_point(env: ObjectNavEnv, i: int) -> torch.Tensor:
    ep = env.episodes[i]
    house = env.store.scene(ep.scene_id).house
    cat = GOAL_CATEGORIES[ep.goal]
    obj = next(o for o in house.objects if o.semantic == cat and o.storey == ep.floor_id)
    x0, y0, x1, y1 = obj.bbox[:4]
    return torch.tensor([(x0 + x1) / 2, (y0 + y1) / 2])


def _drive(store, replan: str, episodes: int = 3, steps: int = 100) -> list[float]:
    """Path length until the agent is within 1 m of a goal object (or ``steps``)."""
    base = ObjectNavEnv("val_mini", num_envs=episodes, store=store, max_steps=steps + 1)
    env = TransformedEnv(base, Compose(RenderRGBD(), SemanticMap(semantic_key=keys.SEMANTIC_GT),
                                       LocalPlanner(replan=replan)))
    td = env.reset()
    goal = torch.stack([_goal_point(base, i) for i in range(episodes)])
    length = torch.full((episodes,), float("nan"))
    for _ in range(steps):
        td = env.step(td.set(keys.GOAL_WORLD, goal))["next"]
        near = (td[keys.POSE][:, :2] - goal).norm(dim=-1) < 1.0
        length = torch.where(near & length.isnan(), td[keys.PATH_LENGTH], length)
    return torch.where(length.isnan(), td[keys.PATH_LENGTH], length).tolist()


def test_lazy_replanning_path_lengths_match_replanning_every_step(store):
    lazy, always = _drive(store, "lazy"), _drive(store, "always")
    for a, b in zip(lazy, always, strict=True):
        assert abs(a - b) <= 0.05 * b + 0.25, (lazy, always)
    assert abs(sum(lazy) - sum(always)) <= 0.05 * sum(always)


def test_planner_rejects_unknown_replan_mode():
    with pytest.raises(ValueError, match="replan"):
        LocalPlanner(replan="sometimes")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_planner_names_a_non_finite_goal(bad):
    env = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2), Compose(
        RenderRGBD(), SemanticMap(semantic_key="semantic_gt"), LocalPlanner()))
    td = env.reset()
    goal = td["pose"][:, :2] + 3.0
    goal[1, 0] = bad
    with pytest.raises(ValueError, match=r"goal_world must be finite.*envs \[1\]"):
        env.step(td.set("goal_world", goal))


def test_reset_envs_gives_the_masked_envs_a_fresh_state_and_keeps_the_others():
    planner, fresh = LocalPlanner(), LocalPlanner()
    planner._ensure_state(3, 20, torch.device("cpu"))
    fresh._ensure_state(3, 20, torch.device("cpu"))
    gen = torch.Generator().manual_seed(4)
    for buf in planner.buffers():
        buf.copy_(torch.rand(buf.shape, generator=gen) * 9)
    before = {name: buf.clone() for name, buf in planner.named_buffers()}
    planner.reset_envs(torch.tensor([True, False, True]))
    for name, buf in planner.named_buffers():
        new = getattr(fresh, name)
        assert torch.equal(buf[1], before[name][1]), name
        assert torch.equal(buf[[0, 2]].isnan(), new[[0, 2]].isnan()), name
        assert torch.equal(buf[[0, 2]].nan_to_num(), new[[0, 2]].nan_to_num()), name


def test_goal_cells_are_the_dilated_category_once_mapped_else_the_goal_point():
    planner = LocalPlanner()
    planner._ensure_state(2, 40, torch.device("cpu"))
    lm = torch.zeros(2, 20, 40, 40, dtype=torch.uint8)  # the map's uint8 channels
    goal_cat = torch.tensor([1, 1])
    channel = category_channel(GOAL_CATEGORIES[1])
    lm[0, channel, 20, 20] = 1  # env 0 has mapped its goal category
    goal, found = planner._goal_cells(lm, goal_cat, torch.tensor([[5, 6], [7, 8]]))
    assert found.dtype == torch.bool and found.tolist() == [True, False]
    assert goal.dtype == torch.bool
    assert torch.equal(goal[0], disk_dilation(lm[0:1, channel] > 0, planner.goal_r)[0])
    assert goal[1].nonzero().tolist() == [[7, 8]]


def test_an_agent_with_no_path_turns_towards_the_first_goal_cell():
    """Unreachable goal (infinite field everywhere): head for the first goal cell in
    row-major order (rows are y), not for a later one."""
    from torchnav.nav.local_planner import FORWARD, LEFT, RIGHT

    planner = LocalPlanner()
    planner._ensure_state(2, 20, torch.device("cpu"))
    planner.field.fill_(math.inf)
    planner.goal_cells.zero_()
    planner.goal_cells[0, 10, 16] = planner.goal_cells[0, 15, 10] = True  # ahead; left
    planner.goal_cells[1, 4, 10] = planner.goal_cells[1, 11, 16] = True  # right; ahead
    here = torch.tensor([[10, 10], [10, 10]])
    pose = torch.zeros(2, 3)  # both face +x
    action = planner._action(here, pose, torch.tensor([True, True]))
    assert action.tolist() == [FORWARD, RIGHT]
    planner.goal_cells[:, :5].zero_()  # env 1's first cell is now the one ahead
    planner.goal_cells[0, 10, 16] = False
    action = planner._action(here, pose, torch.tensor([True, True]))
    assert action.tolist() == [LEFT, FORWARD]
