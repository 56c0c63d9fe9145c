"""The compiled renderer compiles once per stage and shape class, not once per house."""

import functools

import numpy as np
import torch

from torchnav.sim.camera import Camera
from torchnav.sim.episodes import load_split
from torchnav.sim.house import house_from_scene_id
from torchnav.sim.occupancy import nav_grid
from torchnav.sim.renderer import Renderer, RenderSettings
from torchnav.sim.scene_batch import SceneBatch


def _pose(house, rng):
    g = nav_grid(house)
    jj, ii = np.nonzero(g.navigable[0])
    k = int(rng.integers(jj.size))
    return [g.origin[0] + (ii[k] + 0.5) * g.resolution, g.origin[1] + (jj[k] + 0.5) *
            g.resolution, float(rng.uniform(-np.pi, np.pi))]


def test_graphs_stay_bounded_over_many_houses(monkeypatch):
    """Houses of growing size (the scene capacity grows 128 -> 320 in steps of 64), few
    candidates and prisms per band (overflow columns and crowded bands of every count):
    at most two graphs per stage (a static one, then a dynamic one), where one graph per
    capacity and per count of re-rendered columns would soon reach dynamo's recompile
    limit (8) and fall back to eager. The eager backend: the same guards, no codegen."""
    monkeypatch.setattr(torch, "compile", functools.partial(torch.compile, backend="eager"))
    torch._dynamo.reset()
    scenes = sorted(load_split("train").scenes)[::8]
    houses = sorted((house_from_scene_id(s) for s in scenes), key=lambda h: h.primitives.num)
    settings = RenderSettings(candidates=2, band_prisms=8)
    cam = Camera(40, 30)
    compiled, eager = Renderer(cam, settings, compile=True), Renderer(cam, settings)
    rng = np.random.default_rng(0)
    sb = SceneBatch.empty(2, 64, torch.device("cpu"))
    capacities = set()
    for a, b in zip(houses[::2], houses[1::2], strict=False):
        sb = sb.write(torch.arange(2), [a, b])
        capacities.add(sb.capacity)
        pose = torch.tensor([_pose(a, rng), _pose(b, rng)])
        args = (sb, pose, torch.full((2,), 0.88), torch.zeros(2, dtype=torch.long))
        got, want = compiled(*args), eager(*args)
        assert all(torch.equal(got[k], want[k]) for k in want)
    graphs = compiled.compiled_graphs()
    assert len(capacities) >= 4 and set(graphs) >= {"columns", "column_chunk"}
    assert max(graphs.values()) <= 2, graphs
    assert graphs["columns"] == 1, graphs  # static, and blind to the capacity
    assert Renderer(cam).compiled_graphs() == dict.fromkeys(graphs, 0)
