"""``RowResetEnv``: a ``TransformedEnv`` whose partial reset merges the maps byte-wise.

After a partial reset TorchRL merges the reset envs' new observation into the input
tensordict with ``TensorDict.where`` (``torchrl.envs.utils._update_during_reset``): one
``torch.where`` per entry, about ten times a copy over the uint8 maps on the CPU (see
``torchnav.byte_kernels``). The navigation chain has two such layers and MacroStep a
third, so at M = 480 the merges cost as much as a low-level step. ``merged_rows`` gives
that merge's result (every entry, nested ones too, a missing one read as 0) with
``rows_where``; ``RowResetEnv`` uses it for the root ``_reset`` key and leaves every other
case (nested reset keys, full resets) to TorchRL.

>>> import torch
>>> from tensordict import TensorDict
>>> kept = TensorDict({"a": torch.ones(2, 3), "only_kept": torch.ones(2)}, [2])
>>> new = TensorDict({"a": torch.zeros(2, 3)}, [2])
>>> out = merged_rows(torch.tensor([True, False]), new, kept)
>>> out["a"][:, 0].tolist(), out["only_kept"].tolist()
([0.0, 1.0], [0.0, 1.0])
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase, is_tensor_collection
from torchrl.envs import TransformedEnv

from torchnav.byte_kernels import rows_where


def merged_rows(mask: torch.Tensor, new: TensorDictBase, kept: TensorDictBase
                ) -> TensorDictBase:
    """Return ``kept.where(~mask, new, pad=0)``: each entry with the rows of the envs in
    ``mask`` (B,) from ``new`` and the others from ``kept``; an entry that one side lacks
    is 0 in that side's rows. Keys come in ``kept``'s order, then ``new``'s others."""
    out, names = kept.empty(), list(kept.keys())
    names += [k for k in new.keys() if k not in names]  # noqa: SIM118 (iter: the batch)
    for key in names:
        a, b = new.get(key, None), kept.get(key, None)
        like = a if b is None else b
        if is_tensor_collection(like):
            out.set(key, merged_rows(mask, like.empty() if a is None else a,
                                     like.empty() if b is None else b))
            continue
        out.set(key, rows_where(mask, torch.zeros_like(b) if a is None else a,
                                torch.zeros_like(a) if b is None else b))
    return out


class RowResetEnv(TransformedEnv):
    """``TransformedEnv`` whose partial reset over the root ``_reset`` key merges with
    :func:`merged_rows`; the same tensordicts as TorchRL's merge, faster on byte maps.

    Examples:
        >>> from torchnav.sim.env import ObjectNavEnv
        >>> from torchnav.sim.render_rgbd import RenderRGBD
        >>> env = RowResetEnv(ObjectNavEnv("val_mini", num_envs=2), RenderRGBD())
        >>> td = env.reset()
        >>> again = env.reset(td.clone().set("_reset", torch.tensor([[True], [False]])))
        >>> torch.equal(again["depth"][1], td["depth"][1])
        True
    """

    def _reset_proc_data(self, tensordict: TensorDictBase | None,
                         tensordict_reset: TensorDictBase) -> TensorDictBase:
        if tensordict is None or self.reset_keys != ["_reset"] \
                or tensordict.get("_reset", None) is None:
            return super()._reset_proc_data(tensordict, tensordict_reset)
        self._reset_check_done(tensordict, tensordict_reset)
        reset = tensordict.pop("_reset").reshape(*tensordict.shape, -1).any(-1)
        new = tensordict_reset.exclude("_reset")
        if bool(reset.all()):
            return tensordict.update(new, update_batch_size=True)
        return tensordict.update(merged_rows(reset, new, tensordict), update_batch_size=True)
