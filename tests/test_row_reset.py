"""Byte kernels and RowResetEnv: the same tensors as torch.where / any / nonzero and as
TorchRL's partial-reset merge."""

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import TransformedEnv

from torchnav.byte_kernels import rows_any, rows_differ, rows_where, true_cells
from torchnav.chains import NavigationOptions, goal_policy, navigation_env
from torchnav.env_layers import env_layers
from torchnav.row_reset_env import RowResetEnv, merged_rows


@pytest.mark.parametrize("dtype", [torch.uint8, torch.int8, torch.bool, torch.float32])
def test_rows_where_is_torch_where_with_a_row_mask(dtype):
    g = torch.Generator().manual_seed(0)
    a = torch.randint(-3, 4, (5, 3, 6, 7), generator=g).to(dtype)
    b = torch.randint(-3, 4, (5, 3, 6, 7), generator=g).to(dtype)
    mask = torch.tensor([True, False, False, True, False])
    got = rows_where(mask, a, b)
    assert got.dtype == dtype
    assert torch.equal(got, torch.where(mask[:, None, None, None], a, b))
    assert torch.equal(got[1], b[1]) and torch.equal(got[3], a[3])


def test_rows_any_and_true_cells_match_torch():
    g = torch.Generator().manual_seed(1)
    x = torch.rand(4, 16, 24, generator=g) > 0.97
    x[2] = False
    assert rows_any(x).tolist() == x.flatten(1).any(1).tolist() == [True, True, False, True]
    y = x.clone()
    y[1, 4, 5] ^= True
    for a, b in ((x, y), (x.to(torch.uint8), y.to(torch.uint8)), (x.float(), y.float())):
        assert rows_differ(a, b).tolist() == (a != b).flatten(1).any(1).tolist() \
            == [False, True, False, False]
    for grid in (x, x[:, 1:], x[1:, 3:, 5:], torch.zeros(3, 8, dtype=torch.bool)):
        got, ref = true_cells(grid), grid.nonzero(as_tuple=True)
        assert len(got) == len(ref) == grid.dim()
        assert all(torch.equal(a, b) for a, b in zip(got, ref, strict=True))


def test_merged_rows_is_tensordicts_where_with_pad_0():
    g = torch.Generator().manual_seed(2)

    def td(*names):
        return TensorDict({n: torch.randint(0, 9, (3, 4), generator=g).to(torch.uint8)
                           for n in names} | {"nest": TensorDict(
                               {n: torch.rand(3, 2, generator=g) for n in names}, [3])}, [3])

    kept, new = td("both", "kept_only"), td("both", "new_only")
    mask = torch.tensor([False, True, False])
    got, ref = merged_rows(mask, new, kept), kept.where(~mask, new, pad=0)
    assert set(got.keys(True, True)) == set(ref.keys(True, True))
    for key in ref.keys(True, True):
        assert torch.equal(got[key], ref[key]), key
    assert got["kept_only"][1].tolist() == [0, 0, 0, 0]  # reset row: the missing side's 0


def test_the_navigation_chains_partial_reset_merges_as_torchrl_does(store):
    env = navigation_env(NavigationOptions("val_mini", num_envs=3, macro_steps=3), store=store)
    layers = [e for e in env_layers(env) if isinstance(e, TransformedEnv)]
    assert len(layers) == 2 and all(isinstance(e, RowResetEnv) for e in layers)
    policy = goal_policy("frontier")
    nxt = env.step(policy(env.reset()))["next"]
    nxt = env.step(policy(nxt))["next"].set("_reset", torch.tensor([[False], [True], [False]]))
    fresh = env._reset(nxt.clone())
    ours = env._reset_proc_data(nxt.clone(), fresh.clone())
    ref = TransformedEnv._reset_proc_data(env, nxt.clone(), fresh.clone())
    assert ours["local_map"].dtype == torch.uint8
    assert list(ours.keys(True, True)) == list(ref.keys(True, True))
    for key in ref.keys(True, True):
        assert torch.equal(ours[key], ref[key]), key
    assert torch.equal(ours["local_map"][0], nxt["local_map"][0])
    assert torch.equal(ours["local_map"][1], fresh["local_map"][1])
