"""MacroStep: K low-level steps per step, masked early stop, summed rewards, Collector."""

import pytest
import torch
from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.envs import Compose, Transform, TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchnav import keys
from torchnav.chains import NavigationOptions, goal_policy, navigation_env
from torchnav.nav.macro_step import MacroStep
from torchnav.sim.env import FORWARD, LEFT, ObjectNavEnv


class StepReward(Transform):
    """Reward 1 for every low-level step, to see MacroStep's sum."""

    def _step(self, td: TensorDictBase, next_td: TensorDictBase) -> TensorDictBase:
        return next_td.set("reward", torch.ones_like(next_td["reward"]))


def _low(store, max_steps):
    return TransformedEnv(ObjectNavEnv("val_mini", num_envs=2, store=store, max_steps=max_steps),
                          Compose(StepReward()))


def test_macro_step_runs_k_steps_and_stops_at_done(store):
    env = MacroStep(_low(store, max_steps=7), steps=5)
    td = env.reset().set(keys.ACTION, torch.tensor([LEFT, LEFT]))
    out = env.step(td)["next"]
    assert out[keys.MACRO_STEPS].tolist() == [5, 5]
    assert out["reward"].view(-1).tolist() == [5.0, 5.0]
    out = env.step(out.set(keys.ACTION, torch.tensor([LEFT, LEFT])))["next"]
    assert out[keys.MACRO_STEPS].tolist() == [2, 2]  # the step limit ends the episodes
    assert out[keys.EPISODE_STEPS].tolist() == [7, 7]
    assert out["reward"].view(-1).tolist() == [2.0, 2.0]
    assert out["done"].all()


def test_macro_step_masks_an_env_that_stops_early(store):
    env = MacroStep(_low(store, max_steps=50), steps=5)
    td = env.reset().set(keys.ACTION, torch.tensor([0, FORWARD]))  # env 0 calls stop
    out = env.step(td)["next"]
    assert out[keys.MACRO_STEPS].tolist() == [1, 5]
    assert out["reward"].view(-1).tolist() == [1.0, 5.0]
    assert out["done"].view(-1).tolist() == [True, False]


def test_navigation_chain_passes_check_env_specs_and_runs_in_a_collector(store):
    env = navigation_env(NavigationOptions("val_mini", num_envs=2, macro_steps=2, max_steps=6),
                         store=store)
    check_env_specs(env)
    policy = goal_policy("frontier")
    collector = Collector(env, policy, frames_per_batch=4, total_frames=8,
                          auto_register_policy_transforms=False)
    batches = list(collector)
    collector.shutdown()
    assert len(batches) == 2
    assert batches[0]["next", keys.MACRO_STEPS].max() <= 2
    assert batches[0][keys.GOAL].shape == (2, 2, 2)


def test_a_slimmed_batch_steps_like_the_full_one(store):
    """MacroStep keeps the inner observation itself, so the keys above it can be dropped."""
    from torchrl.envs import ExcludeTransform

    from torchnav.chains import policy_env
    from torchnav.policy.actor_critic import ActorCritic, PolicySpec

    spec = PolicySpec(action="discrete", obs="compressed", network="semexp", pool=4)
    options = NavigationOptions("val_mini", num_envs=2, macro_steps=3, max_steps=20)
    full = policy_env(spec, options, store=store)
    heavy = ("depth", "semantic", "semantic_gt", "instance_gt", "local_map", "global_map")
    slim = policy_env(spec, options, store=store)
    slim.append_transform(ExcludeTransform(*heavy))
    torch.manual_seed(0)
    ac = ActorCritic(spec)
    tf, ts = full.reset(), slim.reset()
    assert not set(heavy) & set(ts.keys())
    assert "rgb" not in tf  # the gt detector reads no colour image: none rendered
    for _ in range(3):
        tf = full.step_mdp(full.step(ac.act(tf, sample=False)))
        ts = slim.step_mdp(slim.step(ac.act(ts, sample=False)))
        for key in ("pose", "map_rgb", "episode_steps", "goal_index"):
            assert torch.equal(tf[key], ts[key]), key
    assert not set(heavy) & set(ts.keys())


def test_after_a_partial_reset_the_inner_loop_sees_every_envs_observation(store):
    """The envs not reset go on from their own last observation (TorchRL's partial reset
    returns zeros for them, which must not reach the planner)."""
    env = navigation_env(NavigationOptions("val_mini", num_envs=2, macro_steps=3),
                         store=store)
    policy = goal_policy("frontier")
    nxt = env.step(policy(env.reset()))["next"]
    nxt = env.step(policy(nxt))["next"]
    out = env.reset(nxt.clone().set("_reset", torch.tensor([[True], [False]])))
    seen = env.base_env._last
    assert out["episode_steps"].tolist() == [0, 6]
    for key in ("pose", "episode_steps", "local_map", "local_map_origin", "goal_distance"):
        assert torch.equal(seen[key], out[key]), key


def test_a_nan_or_infinite_goal_is_refused_before_any_step(store):
    from torchnav.nav.local_planner import LocalPlanner
    from torchnav.perception.semantic_map import SemanticMap
    from torchnav.sim.render_rgbd import RenderRGBD

    base = ObjectNavEnv("val_mini", num_envs=2, store=store)
    env = MacroStep(TransformedEnv(base, Compose(
        RenderRGBD(), SemanticMap(semantic_key="semantic_gt"), LocalPlanner())), steps=3)
    td = env.reset()
    goal = td["pose"][:, :2] + 3.0
    for bad in (float("nan"), float("inf")):
        with pytest.raises(ValueError, match=rf"^goal_world=\[{bad}, .*\] in env 1: must be "
                                             "finite"):
            env.step(td.clone().set(keys.GOAL_WORLD, goal.clone().index_put_(
                (torch.tensor([1]), torch.tensor([0])), torch.tensor(bad))))
        assert base.steps.tolist() == [0, 0]  # no low-level step ran on it
    out = env.step(td.set(keys.GOAL_WORLD, goal))["next"]
    assert out[keys.MACRO_STEPS].tolist() == [3, 3]
