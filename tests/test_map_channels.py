"""env_planes: the same planes as advanced indexing, for any env subset and layout."""

import torch

from torchnav.map_channels import env_planes


def test_env_planes_is_advanced_indexing():
    g = torch.Generator().manual_seed(0)
    maps = torch.randint(0, 255, (5, 20, 7, 9), generator=g, dtype=torch.uint8)
    envs, channels = torch.tensor([4, 0, 2]), torch.tensor([19, 3, 3])
    for x in (maps, maps[:, :, 1:, ::2]):  # contiguous, and a strided view
        got = env_planes(x, envs, channels)
        assert got.shape == (3, *x.shape[2:])
        assert torch.equal(got, x[envs, channels])
    assert env_planes(maps, envs[:0], channels[:0]).shape == (0, 7, 9)
