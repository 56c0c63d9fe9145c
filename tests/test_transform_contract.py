"""The contract every transform of the chains keeps (in the spirit of TorchRL's transform
tests): specs that hold in a chain at batch sizes 1 and N, a clone that owns its state,
a partial reset that leaves the other envs alone, and a state_dict that round-trips."""

import pytest
import torch
from torchrl.envs import TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchnav.chains import NavigationOptions, goal_policy, navigation_env, policy_env
from torchnav.nav.macro_step import MacroStep
from torchnav.policy.actor_critic import ActorCritic, PolicySpec
from torchnav.sim.env import ObjectNavEnv
from torchnav.stateful import StatefulTransform

SMALL = dict(network="semexp", pool=4)


def _options(num_envs: int, **kw) -> NavigationOptions:
    return NavigationOptions("val_mini", num_envs=num_envs, macro_steps=2, max_steps=40, **kw)


def _transforms(env) -> list:
    """Every transform of a chain: the low-level ones, then those once per goal step."""
    return list(env.base_env.env.transform) + list(env.transform)


def _state(env) -> dict[str, torch.Tensor]:
    return {f"{i}.{k}": v.clone() for i, t in enumerate(_transforms(env))
            for k, v in t.state_dict().items() if isinstance(v, torch.Tensor)}


def _goals(env, td):
    torch.manual_seed(0)
    return goal_policy("random")(td)


@pytest.mark.parametrize("num_envs", [1, 3])
def test_navigation_chain_specs_hold(num_envs, store):
    env = navigation_env(_options(num_envs, video=True), store=store)
    check_env_specs(env, seed=0)


@pytest.mark.parametrize("action", ["continuous", "discrete", "frontier"])
@pytest.mark.parametrize("num_envs", [1, 2])
def test_policy_chain_specs_hold(action, num_envs, store):
    env = policy_env(PolicySpec(action=action, obs="standard", **SMALL), _options(num_envs),
                     store=store)
    check_env_specs(env, seed=0)


def test_every_stateful_transform_is_a_stateful_transform(store):
    """A transform holding per-env tensors must register them (so clone/save work)."""
    env = navigation_env(_options(2, video=True), store=store)
    td = env.reset()
    env.step(_goals(env, td))
    module_internals = set(vars(torch.nn.Module()))
    for t in _transforms(env):
        loose = [k for k, v in vars(t).items() if k not in module_internals
                 and isinstance(v, torch.Tensor | dict)]
        assert loose == [], f"{type(t).__name__} keeps per-env state outside buffers: {loose}"


def test_a_cloned_chain_owns_its_state(store):
    a = navigation_env(_options(2, video=True), store=store)
    td = a.reset()
    a.step(_goals(a, td))
    for t in _transforms(a):
        if isinstance(t, StatefulTransform):
            twin = t.clone()
            shared = [k for k, v in t._buffers.items() if v is not None
                      and v.data_ptr() == twin._buffers[k].data_ptr()]
            assert shared == [], f"{type(t).__name__}.clone() shares {shared}"
    before = _state(a)
    low = a.base_env.env
    b_low = TransformedEnv(ObjectNavEnv("val_mini", num_envs=2, seed=1, store=store),
                           low.transform.clone())
    b = TransformedEnv(MacroStep(b_low, 2), a.transform.clone())
    tb = b.reset()
    b.step(_goals(b, tb))
    after = _state(a)
    assert before.keys() == after.keys()
    changed = [k for k in before if not torch.equal(before[k], after[k])]
    assert changed == [], f"stepping the clone changed the original's state: {changed}"


def test_a_partial_reset_leaves_the_other_envs_state(store):
    env = navigation_env(_options(2, video=True), store=store)
    td = env.reset()
    td = env.step(_goals(env, td))["next"]
    before = _state(env)
    env.reset(td.clone().set("_reset", torch.tensor([[False], [True]])))
    after = _state(env)
    for k, v in before.items():
        if v.dim() and v.numel() % 2 == 0 and v.shape[0] % 2 == 0:
            row0 = v.view(2, -1)[0]
            assert torch.equal(row0, after[k].view(2, -1)[0]), f"{k}: env 0 changed"


def test_state_dict_round_trips_mid_episode(store):
    """Two identical chains step alike; one has its transforms' state wiped and restored
    from the other's state_dict mid-episode, and both go on identically."""
    spec = PolicySpec(action="continuous", obs="compressed", **SMALL)
    a, b = (policy_env(spec, _options(2), store=store) for _ in range(2))
    torch.manual_seed(0)
    ac = ActorCritic(spec)
    ta, tb = a.reset(), b.reset()
    for _ in range(2):
        torch.manual_seed(1)
        ta = a.step_mdp(a.step(ac.act(ta)))
        torch.manual_seed(1)
        tb = b.step_mdp(b.step(ac.act(tb)))
    saved = [t.state_dict() for t in _transforms(a)]
    for t, sd in zip(_transforms(b), saved, strict=True):
        fresh = t.clone()
        for name in fresh._buffers:
            fresh._buffers[name] = None
        fresh.load_state_dict(sd)  # an unsized transform takes a saved state
        assert all(torch.equal(v, fresh.state_dict()[k]) for k, v in sd.items()
                   if isinstance(v, torch.Tensor))
        for buf in t._buffers.values():  # wipe b's state ...
            if buf is not None and buf.is_floating_point():
                buf.fill_(7.0)
            elif buf is not None:
                buf.zero_()
        t.load_state_dict(sd)  # ... and restore it from a's
    for _ in range(2):
        torch.manual_seed(2)
        na = a.step(ac.act(ta))["next"]
        torch.manual_seed(2)
        nb = b.step(ac.act(tb))["next"]
        for key in ("local_map", "goal_distance", "map_rgb", "pose", "reward"):
            assert torch.equal(na[key], nb[key]), key
        ta, tb = na, nb


def _bound_bytes(spec) -> int:
    """Bytes held by the bounds of a spec's leaves (what a spec clone copies)."""
    boxes = (getattr(leaf, "space", None) for leaf in spec.values(True, True))
    return sum(t.numel() * t.element_size() for box in boxes
               for t in (getattr(box, "_low", None), getattr(box, "_high", None))
               if isinstance(t, torch.Tensor))


@pytest.mark.parametrize("obs", ["standard", "compressed"])
def test_spec_bounds_stay_small_and_grow_only_by_scalars_with_the_batch(obs, store):
    sizes = [_bound_bytes(policy_env(PolicySpec(obs=obs, **SMALL), _options(b),
                                     store=store).observation_spec) for b in (1, 4)]
    assert sizes[1] < 3_000_000  # the 24 x 240 x 240 map_std alone took 22 MB at B = 4
    assert sizes[1] - sizes[0] < 3 * 1024  # per env: the scalar entries' bounds only


def test_a_reset_leaves_no_state_of_the_previous_episode(store):
    """Whatever ran in a slot before, a reset to the same episodes gives the same state as
    a fresh chain's: every buffer is scrambled first, so state a reset forgets shows."""
    from torchnav.eval.runner import objectnav_env

    used = navigation_env(_options(2, video=True), store=store)
    td = used.reset()
    used.step(_goals(used, td))
    for t in _transforms(used):
        for name, buf in t._buffers.items():
            if buf is None or name in t._non_persistent_buffers_set:  # scratch, kept zero
                continue
            if buf.is_floating_point():
                buf.uniform_(-3.0, 3.0)
            elif buf.dtype == torch.bool:
                buf.bernoulli_(0.5)
            else:
                buf.random_(0, 3)
    objectnav_env(used).source.seed(0)  # hand out the first episodes again
    used.reset()
    fresh = navigation_env(_options(2, video=True), store=store)
    fresh.reset()
    a, b = _state(used), _state(fresh)
    kept = [k for k in b if not torch.equal(a[k].nan_to_num(-99.0), b[k].nan_to_num(-99.0))]
    names = {f"{i}.": type(t).__name__ for i, t in enumerate(_transforms(fresh))}
    assert kept == [], "state a reset keeps: " + ", ".join(
        f"{names[k.split('.')[0] + '.']}.{k.split('.', 1)[1]}" for k in kept)
