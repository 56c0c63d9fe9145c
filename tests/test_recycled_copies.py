"""RecycledCopies: a copy handed out is reused only once nothing holds it (no reference,
view, tensordict entry or NumPy array), and every copy equals its source."""

import torch
from tensordict import TensorDict

from torchnav.perception.recycled_copies import RecycledCopies


def _free_reuse(copies: RecycledCopies, ptr: int) -> bool:
    return copies.copy(torch.full((2, 3), 9.0)).data_ptr() == ptr


def test_copies_equal_their_source_and_are_contiguous():
    copies = RecycledCopies()
    src = torch.arange(24.0).view(4, 6)[1:3, 1:4]  # a strided view
    for _ in range(3):
        out = copies.copy(src)
        assert torch.equal(out, src) and out.is_contiguous()
        del out


def test_a_free_copy_is_reused():
    copies = RecycledCopies()
    ptr = copies.copy(torch.zeros(2, 3)).data_ptr()
    assert _free_reuse(copies, ptr)


def test_a_held_copy_is_not_reused():
    holders = {
        "reference": lambda t: t,
        "view": lambda t: t[0],
        "tensordict": lambda t: TensorDict({"x": t}, []),
        "numpy": lambda t: t.numpy(),
    }
    for name, hold in holders.items():
        copies = RecycledCopies()
        out = copies.copy(torch.zeros(2, 3))
        ptr, held = out.data_ptr(), hold(out)
        del out
        again = copies.copy(torch.ones(2, 3))
        assert again.data_ptr() != ptr, name
        assert float(torch.as_tensor(held["x"] if isinstance(held, TensorDict) else held)
                     .sum()) == 0.0, name  # what the holder sees is unchanged


def test_only_a_matching_shape_is_reused():
    copies = RecycledCopies()
    ptr = copies.copy(torch.zeros(2, 3)).data_ptr()
    other = copies.copy(torch.arange(5.0))
    assert other.tolist() == [0.0, 1.0, 2.0, 3.0, 4.0] and other.data_ptr() != ptr
    assert _free_reuse(copies, ptr)
