"""Actor-critic, action spaces, rewards, backbones and the PPO update."""

import math

import pytest
import torch
import torch.nn.functional as F
from _frontier_bandit import bandit_batch, bandit_curve, right_probability
from tensordict import TensorDict
from torchvision.models import VisionTransformer, resnet18

from torchnav import keys
from torchnav.chains import NavigationOptions, policy_env
from torchnav.nav.candidate_goal import CandidateGoal
from torchnav.policy.actor_critic import ActorCritic, PolicySpec
from torchnav.policy.backbones import backbone, load_backbone_weights
from torchnav.policy.beta import IndependentBeta
from torchnav.policy.checkpoint import load_actor_critic, save_atomic
from torchnav.policy.frontier_candidates import FrontierCandidates
from torchnav.policy.map_encoder import MapEncoder, max_pooled
from torchnav.policy.ppo_update import PPOSettings, PPOUpdate
from torchnav.policy.sigmoid_gaussian import IndependentSigmoidGaussian
from torchnav.rewards import ObjectNavReward

SMALL = dict(network="semexp", pool=1)


@pytest.fixture(scope="module", params=[("continuous", "beta"),
                                        ("continuous", "beta_free"),
                                        ("continuous", "sigmoid_gaussian"),
                                        ("discrete", "beta"), ("frontier", "beta")])
def env_and_policy(request):
    action, dist = request.param
    spec = PolicySpec(action=action, goal_distribution=dist, **SMALL)
    env = policy_env(spec, NavigationOptions("val_mini", num_envs=3, macro_steps=2))
    torch.manual_seed(0)
    return env, ActorCritic(spec)


def test_actor_output_matches_the_env_action_spec(env_and_policy):
    env, ac = env_and_policy
    td = env.reset()
    for _ in range(2):
        td = ac.act(td)
        key = ac.spec.action_key
        assert env.full_action_spec[key].is_in(td[key])
        if key == keys.GOAL:
            assert bool(((td[key] > 0) & (td[key] < 1)).all())
        else:
            assert td[key].dtype == torch.int64
            assert bool(((td[key] >= 0) & (td[key] < ac.spec.num_choices)).all())
            if ac.spec.action == "frontier":  # never an empty slot
                rows = torch.arange(3)
                assert bool(td[keys.FRONTIER_MASK][rows, td[key]].all())
        assert torch.isfinite(td[ac.log_prob_key]).all()
        td = env.step(td)["next"]


def test_masked_frontier_slots_are_never_sampled():
    ac = ActorCritic(PolicySpec(action="frontier", **SMALL))
    mask = torch.zeros(64, 8, dtype=torch.bool)
    mask[:, 2] = mask[:, 5] = True
    td = TensorDict({keys.MAP_RGB: torch.zeros(64, 3, 240, 240, dtype=torch.uint8),
                     keys.ORIENTATION: torch.zeros(64, dtype=torch.long),
                     keys.GOAL_CATEGORY: torch.zeros(64, dtype=torch.long),
                     keys.FRONTIER_FEATURES: torch.rand(64, 8, 4), keys.FRONTIER_MASK: mask},
                    [64])
    idx = ac.act(td)[keys.GOAL_INDEX]
    assert set(idx.tolist()) <= {2, 5} and len(set(idx.tolist())) == 2


def test_beta_log_prob_is_finite_at_the_square_edges():
    d = IndependentBeta(torch.full((1, 2), 2.0), torch.full((1, 2), 3.0))
    lp = d.log_prob(torch.tensor([[0.0, 1.0]]))
    assert torch.isfinite(lp).all()
    # Beta(2, 3) density at 0.3: 12 * 0.3 * 0.7^2
    ref = 2 * math.log(12 * 0.3 * 0.7 ** 2)
    assert d.log_prob(torch.tensor([[0.3, 0.3]])).item() == pytest.approx(ref, rel=1e-5)


def test_sigmoid_gaussian_log_prob_is_the_change_of_variables():
    d = IndependentSigmoidGaussian(torch.tensor([[0.3, -1.0]]), torch.tensor([[2.0, 0.5]]))
    y = torch.tensor([[0.8, 0.25]])

    def ref(v, mu, s):  # log N(logit v; mu, s) - log |d sigmoid / dz| at z = logit v
        z = math.log(v / (1 - v))
        return (-0.5 * ((z - mu) / s) ** 2 - math.log(s * math.sqrt(2 * math.pi))
                - math.log(v * (1 - v)))

    assert d.log_prob(y).item() == pytest.approx(ref(0.8, 0.3, 2.0) + ref(0.25, -1.0, 0.5),
                                                 rel=1e-5)
    assert torch.isfinite(d.log_prob(torch.tensor([[0.0, 1.0]]))).all()
    assert d.deterministic_sample[0].tolist() == pytest.approx([0.57444, 0.26894], abs=1e-5)


def test_sigmoid_gaussian_goals_spread_to_the_edges_as_the_std_grows():
    """A unimodal Beta (concentrations >= 1) never puts more goals near the map's edges
    than uniform does; SemExp's family does once its std is large."""
    torch.manual_seed(0)
    ac = ActorCritic(PolicySpec(goal_distribution="sigmoid_gaussian", **SMALL))
    td = _fixed_batch(ac.spec, 2, 1)[:, 0]

    def edge_share():
        goals = torch.cat([ac.act(td.clone())[keys.GOAL] for _ in range(500)])
        return float(((goals < 0.1) | (goals > 0.9)).float().mean())

    assert edge_share() < 0.1  # N(0, 1) under the sigmoid: 3% of goals (uniform: 20%)
    with torch.no_grad():
        ac.actor.module[0].module.log_std.fill_(math.log(5.0))
    assert edge_share() > 0.5  # N(0, 25): 66%


def test_candidate_goal_maps_fixed_and_frontier_indices():
    fixed = CandidateGoal([[0.1, 0.2], [0.9, 0.8]])
    td = TensorDict({keys.GOAL_INDEX: torch.tensor([1, 0])}, [2])
    assert torch.allclose(fixed.inv(td)[keys.GOAL], torch.tensor([[0.9, 0.8], [0.1, 0.2]]))
    front = CandidateGoal(3)
    goals = torch.arange(12.0).view(2, 3, 2) / 12
    td = TensorDict({keys.GOAL_INDEX: torch.tensor([2, 1]), keys.FRONTIER_GOALS: goals}, [2])
    assert torch.equal(front.inv(td)[keys.GOAL], torch.stack([goals[0, 2], goals[1, 1]]))
    with pytest.raises(ValueError, match="goal_index"):
        front.inv(td.set(keys.GOAL_INDEX, torch.tensor([3, 0])))
    for bad in ([1.7, 0.0], [float("nan"), 1.0]):  # refused, not truncated to 1 or -2**63
        with pytest.raises(ValueError, match=r"^goal_index=\[(1.7\d*|nan), .*: each must be an "
                                             "integer in 0..2, not a fraction or NaN"):
            front.inv(td.set(keys.GOAL_INDEX, torch.tensor(bad)))
    assert torch.equal(front.inv(td.set(keys.GOAL_INDEX, torch.tensor([2.0, 1.0])))[keys.GOAL],
                       torch.stack([goals[0, 2], goals[1, 1]]))  # a whole float is an index
    with pytest.raises(ValueError, match="candidates"):
        CandidateGoal([[0.1, 1.5]])


def test_frontier_candidates_rank_clusters_by_size():
    # 10 cm cells; two explored free blocks far apart: the larger one's ring is slot 0
    gm = torch.zeros(1, 4, 80, 80, dtype=torch.uint8)
    gm[0, 1, 5:15, 5:15] = 1  # 10 x 10 block: ring of 36 cells
    gm[0, 1, 40:70, 40:70] = 1  # 30 x 30 block: ring of 116 cells
    td = TensorDict({keys.GLOBAL_MAP: gm, keys.GLOBAL_MAP_ORIGIN: torch.zeros(1, 2),
                     keys.MAP_ORIGIN: torch.zeros(1, 2),
                     keys.POSE: torch.tensor([[5.5, 5.5, 0.0]])}, [1])
    out = FrontierCandidates(4, map_size=160, band=(0.0, 100.0)).candidates(td)
    assert out[keys.FRONTIER_MASK].tolist() == [[True, False, False, False]]
    # only the block the agent stands in is "the largest explored free region"
    gm[0, 1, 5:15, 5:15] = 0
    gm[0, 1, 20:40, 40:41] = 1  # a corridor joins a second lobe to the big block
    gm[0, 1, 5:20, 30:50] = 1
    out = FrontierCandidates(4, map_size=160, band=(0.0, 100.0), obstacle_dilation=0
                             ).candidates(td)
    assert out[keys.FRONTIER_MASK][0, 0]
    sizes = out[keys.FRONTIER_FEATURES][0, :, 2]
    valid = out[keys.FRONTIER_MASK][0]
    assert torch.all(sizes[valid][:-1] >= sizes[valid][1:])  # largest first
    goals = out[keys.FRONTIER_GOALS][0]
    assert torch.equal(goals[~valid], goals[:1].expand(int((~valid).sum()), 2))


def test_frontier_candidates_fall_back_behind_the_agent():
    gm = torch.zeros(1, 4, 80, 80, dtype=torch.uint8)
    td = TensorDict({keys.GLOBAL_MAP: gm, keys.GLOBAL_MAP_ORIGIN: torch.zeros(1, 2),
                     keys.MAP_ORIGIN: torch.zeros(1, 2),
                     keys.POSE: torch.tensor([[4.0, 4.0, 0.0]])}, [1])  # facing +x
    out = FrontierCandidates(2, map_size=160).candidates(td)
    assert out[keys.FRONTIER_MASK].tolist() == [[True, False]]
    row, col = (out[keys.FRONTIER_GOALS][0, 0] * 8.0).tolist()  # metres in the 8 m window
    assert row == pytest.approx(4.05, abs=0.06) and col == pytest.approx(1.05, abs=0.06)


def test_reward_type2_and_unreachable_progress():
    cur = TensorDict({keys.EXPLORED_AREA: torch.tensor([1.0, 1.0]),
                      keys.DISTANCE_TO_GOAL: torch.tensor([4.0, math.inf])}, [2])
    nxt = TensorDict({keys.EXPLORED_AREA: torch.tensor([6.0, 1.0]),
                      keys.DISTANCE_TO_GOAL: torch.tensor([1.0, 2.0]),
                      keys.SUCCESS: torch.tensor([True, False]),
                      keys.MACRO_STEPS: torch.tensor([10, 25])}, [2])
    r2 = ObjectNavReward("type2", exploration=0.1, success=2.0, step_penalty=0.01)
    assert r2.reward(cur, nxt).tolist() == pytest.approx([0.5 + 2.0 - 0.1, -0.25])
    r1 = ObjectNavReward("type1", exploration=0.1, progress=0.5)
    assert r1.reward(cur, nxt).tolist() == pytest.approx([0.5 + 1.5, 0.0])
    with pytest.raises(ValueError, match="type1"):
        ObjectNavReward("type3")


def test_env_reward_counts_explored_area_gain():
    spec = PolicySpec(**SMALL)
    env = policy_env(spec, NavigationOptions("val_mini", num_envs=2, macro_steps=3), "type2",
                     reward_options=dict(exploration=1.0, success=0.0, step_penalty=0.0))
    td = env.reset()
    td = env.step(ActorCritic(spec).act(td))
    gain = td["next", keys.EXPLORED_AREA] - td[keys.EXPLORED_AREA]
    assert td["next", "reward"].view(-1).tolist() == pytest.approx(gain.tolist())
    assert bool((td[keys.EXPLORED_AREA] > 0.0).all())  # the first frame already maps some


def _fixed_batch(spec: PolicySpec, b: int = 4, t: int = 6) -> TensorDict:
    g = torch.Generator().manual_seed(0)

    def obs():
        return {keys.MAP_RGB: torch.randint(0, 255, (b, t, 3, 240, 240), generator=g,
                                            dtype=torch.uint8),
                keys.ORIENTATION: torch.randint(0, 72, (b, t), generator=g),
                keys.GOAL_CATEGORY: torch.randint(0, 6, (b, t), generator=g)}

    batch = TensorDict({**obs(), "next": TensorDict({
        **obs(), "reward": torch.rand(b, t, 1, generator=g),
        "done": torch.zeros(b, t, 1, dtype=torch.bool),
        "terminated": torch.zeros(b, t, 1, dtype=torch.bool)}, [b, t])}, [b, t])
    return batch


@pytest.mark.parametrize("dist", ["beta", "beta_free", "sigmoid_gaussian"])
def test_one_ppo_update_lowers_the_loss_on_a_fixed_batch(dist):
    torch.manual_seed(0)
    spec = PolicySpec(goal_distribution=dist, **SMALL)
    ac = ActorCritic(spec)
    batch = _fixed_batch(spec)
    ac.act(batch)  # the behaviour policy's goals and log-probs
    upd = PPOUpdate(ac, PPOSettings(lr=1e-3, epochs=4, minibatch=8))
    flat = upd.advantages(batch.clone()).select(*upd._keep).reshape(-1)

    def total():
        with torch.no_grad():
            out = upd.losses(flat.clone())
        return float(out["loss_objective"] + out["loss_critic"] + out["loss_entropy"])

    before = total()
    stats = upd(batch)
    assert total() < before - 1e-3
    assert stats["lr"] == 1e-3 and 0 <= stats["clip_fraction"] <= 1


def test_raw_advantages_reach_the_objective_unless_normalised():
    torch.manual_seed(0)
    spec = PolicySpec(action="discrete", **SMALL)
    ac = ActorCritic(spec)
    batch = _fixed_batch(spec)
    ac.act(batch)  # the behaviour policy is the current one: every ratio is 1
    for norm in (False, True):
        upd = PPOUpdate(ac, PPOSettings(normalize_advantage=norm))
        flat = upd.advantages(batch.clone()).select(*upd._keep).reshape(-1)
        with torch.no_grad():
            objective = float(upd.losses(flat.clone())["loss_objective"])
        raw = -float(flat["advantage"].mean())  # rewards in [0, 1), critic near 0: far from 0
        assert objective == pytest.approx(0.0 if norm else raw, abs=1e-5)
    assert abs(raw) > 0.5


def test_linear_schedule_decays_the_learning_rate():
    ac = ActorCritic(PolicySpec(**SMALL))
    upd = PPOUpdate(ac, PPOSettings(lr=1e-3, lr_schedule="linear"), total_updates=4)
    for _ in range(2):
        upd.optimizer.step()  # no gradients: leaves the weights, keeps the usual order
        upd.scheduler.step()
    assert upd.optimizer.param_groups[0]["lr"] == pytest.approx(5e-4)
    with pytest.raises(ValueError, match="lr_schedule"):
        PPOSettings(lr_schedule="cosine")


def test_checkpoint_round_trip_and_wrong_architecture(tmp_path):
    torch.manual_seed(1)
    spec = PolicySpec(action="discrete", **SMALL)
    ac = ActorCritic(spec)
    path = tmp_path / "policy.pt"
    save_atomic({"spec": spec.as_dict(), "model": ac.state_dict()}, path)
    back = load_actor_critic(path, expect=spec)
    td = _fixed_batch(spec, 2, 1)[:, 0]
    a, b = ac.trunk(td.clone())[keys.HIDDEN], back.trunk(td.clone())[keys.HIDDEN]
    assert torch.equal(a, b)
    with pytest.raises(ValueError, match="built for network=semexp, obs=compressed, "
                                         "action=discrete; this run asks for action=continuous"):
        load_actor_critic(path, expect=PolicySpec(action="continuous", **SMALL))
    continuous = PolicySpec(**SMALL)
    old = {k: v for k, v in continuous.as_dict().items() if k != "goal_distribution"}
    save_atomic({"spec": old, "model": ActorCritic(continuous).state_dict()}, path)
    assert load_actor_critic(path, expect=continuous).spec == continuous  # stored before
    with pytest.raises(ValueError, match="goal_distribution=beta; this run asks for "
                                         "goal_distribution=sigmoid_gaussian"):
        load_actor_critic(path, expect=PolicySpec(goal_distribution="sigmoid_gaussian",
                                                  **SMALL))
    torch.save({"weights": 1}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="not a torchnav policy checkpoint"):
        load_actor_critic(tmp_path / "other.pt")


def test_observation_the_backbone_cannot_take():
    enc = MapEncoder("semexp", in_channels=24, map_size=240)
    with pytest.raises(ValueError, match=r"\(24, 240, 240\)"):
        enc(torch.zeros(1, 3, 240, 240), torch.zeros(1, dtype=torch.long),
            torch.zeros(1, dtype=torch.long))
    with pytest.raises(ValueError, match="patches_per_side"):
        backbone("vit", 3, 250)
    with pytest.raises(ValueError, match="network='alexnet'"):
        backbone("alexnet", 3, 240)
    with pytest.raises(ValueError, match="obs='rgbd'"):
        PolicySpec(obs="rgbd")
    with pytest.raises(ValueError, match="goal_distribution='gaussian'.*sigmoid_gaussian"):
        PolicySpec(goal_distribution="gaussian")


def test_pretrained_resnet_weights_load_with_an_adapted_first_conv(tmp_path):
    ref = resnet18(weights=None)
    torch.save(ref.state_dict(), tmp_path / "r18.pth")
    net, _ = backbone("resnet18", 24, 120)
    load_backbone_weights(net, tmp_path / "r18.pth")
    assert torch.equal(net.layer3[0].conv1.weight, ref.layer3[0].conv1.weight)
    want = ref.conv1.weight.mean(1, keepdim=True).repeat(1, 24, 1, 1) * 3 / 24
    assert torch.allclose(net.conv1.weight, want)
    # a constant image gives the same first-layer response with 3 or 24 channels
    x3, x24 = torch.ones(1, 3, 32, 32), torch.ones(1, 24, 32, 32)
    mean_ref = torch.nn.functional.conv2d(x3, ref.conv1.weight.mean(1, keepdim=True).repeat(
        1, 3, 1, 1), stride=2, padding=3)
    assert torch.allclose(net.conv1(x24), mean_ref, atol=1e-5)
    with pytest.raises(FileNotFoundError, match="never downloaded"):
        load_backbone_weights(net, tmp_path / "missing.pth")


def test_pretrained_vit_weights_resize_patches_and_positions(tmp_path):
    ref = VisionTransformer(64, 16, 2, 2, 32, 64)  # a 4 x 4 grid of 16-px patches
    torch.save(ref.state_dict(), tmp_path / "vit.pth")
    net, width = backbone("vit", 3, 96, patches_per_side=2, vit_layers=2, vit_heads=2,
                          vit_width=32, vit_mlp=64)  # a 2 x 2 grid of 48-px patches
    load_backbone_weights(net, tmp_path / "vit.pth")
    assert width == 32 and net.conv_proj.weight.shape == (32, 3, 48, 48)
    assert torch.equal(net.encoder.layers[1].mlp[0].weight, ref.encoder.layers[1].mlp[0].weight)
    assert net.encoder.pos_embedding.shape == (1, 5, 32)
    assert torch.equal(net.encoder.pos_embedding[:, 0], ref.encoder.pos_embedding[:, 0])
    # the resized kernel keeps a constant patch's response (area-rescaled)
    x_ref, x_new = torch.ones(1, 3, 16, 16), torch.ones(1, 3, 48, 48)
    r = torch.nn.functional.conv2d(x_ref, ref.conv_proj.weight)
    n = torch.nn.functional.conv2d(x_new, net.conv_proj.weight)
    assert torch.allclose(r, n, rtol=0.05, atol=0.05)


def _quadrant_bandit(n: int, size: int, g: torch.Generator) -> tuple[TensorDict, torch.Tensor]:
    """One-step episodes whose map is dark but for one bright quadrant; the right action
    is the corner candidate inside it (candidates are (row, col) fractions)."""
    right = torch.randint(0, 4, (n,), generator=g)
    rgb = torch.zeros(n, 1, 3, size, size, dtype=torch.uint8)
    half = size // 2
    for i, c in enumerate(right.tolist()):
        r0, c0 = half * (c // 2), half * (c % 2)
        rgb[i, 0, :, r0:r0 + half, c0:c0 + half] += 200
    obs = {keys.MAP_RGB: rgb, keys.ORIENTATION: torch.zeros(n, 1, dtype=torch.long),
           keys.GOAL_CATEGORY: torch.zeros(n, 1, dtype=torch.long)}
    return TensorDict({**obs, "next": TensorDict(
        {**obs, "done": torch.ones(n, 1, 1, dtype=torch.bool),
         "terminated": torch.ones(n, 1, 1, dtype=torch.bool)}, [n, 1])}, [n, 1]), right


def test_ppo_learns_a_contextual_bandit_from_the_map():
    """The whole update (sampled actions, GAE, clipped loss, Adam) must learn which corner
    the map points at: reward 1 for the corner in the bright quadrant, else 0."""
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(0)
    ac = ActorCritic(PolicySpec(action="discrete", network="semexp", map_size=48))
    upd = PPOUpdate(ac, PPOSettings(lr=3e-3, epochs=4, minibatch=64))

    def right_probability(td, right):
        with torch.no_grad():
            logits = ac.policy(td.clone())["logits"][:, 0]
        return float(logits.softmax(-1).gather(1, right[:, None]).mean())

    test, test_right = _quadrant_bandit(64, 48, g)
    probs = [right_probability(test, test_right)]
    for _ in range(16):
        batch, right = _quadrant_bandit(64, 48, g)
        ac.act(batch)
        hit = batch[keys.GOAL_INDEX][:, 0] == right
        batch["next", "reward"] = hit.float().view(-1, 1, 1)
        upd(batch)
        probs.append(right_probability(test, test_right))
    assert 0.2 < probs[0] < 0.3  # near uniform over the 4 corners
    # lr 3e-3 learns in 16 updates but oscillates: the mean of the last 4 (seeds 0-3: 0.55-0.9)
    assert sum(probs[-4:]) / 4 > 0.45


def test_sigmoid_gaussian_learns_far_goals_through_its_mean_not_its_std():
    """Reward 1 for a goal far from the agent (the local map's centre): PPO at the proof
    runs' learning rate must learn it, and it does by moving the state-dependent mean to
    one far side: the learned std, the symmetric way to far goals, stays near 1 (the
    fixed shift of proof-of-learning run 8)."""
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(0)
    ac = ActorCritic(PolicySpec(action="continuous", goal_distribution="sigmoid_gaussian",
                                network="semexp", map_size=48))
    upd = PPOUpdate(ac, PPOSettings(lr=7e-4, epochs=4, minibatch=32))
    shares = []
    for _ in range(12):
        batch, _ = _quadrant_bandit(160, 48, g)
        ac.act(batch)
        far = ((batch[keys.GOAL][:, 0] - 0.5).abs().amax(-1) > 0.3).float()
        shares.append(float(far.mean()))
        batch["next", "reward"] = far.view(-1, 1, 1)
        upd(batch)
    with torch.no_grad():
        loc = ac.policy(batch.clone())["loc"][:, 0]
    log_std = next(v for k, v in ac.actor.named_parameters() if k.endswith("log_std"))
    assert shares[0] < 0.45 and sum(shares[-3:]) / 3 > 0.8
    assert float(torch.sigmoid(loc).sub(0.5).abs().amax(-1).mean()) > 0.3
    assert float(log_std.detach().abs().max()) < 0.2


def test_free_beta_starts_uniform_and_learns_far_goals_by_turning_u_shaped():
    """The same far-goal reward: the free Beta starts exactly uniform (log-density 0, the
    random-goal policy's distribution) and learns far goals symmetrically, with all four
    concentrations falling below 1 (U-shaped), not by a shift to one side."""
    torch.manual_seed(0)
    g = torch.Generator().manual_seed(0)
    ac = ActorCritic(PolicySpec(action="continuous", goal_distribution="beta_free",
                                network="semexp", map_size=48))
    upd = PPOUpdate(ac, PPOSettings(lr=2.5e-3, epochs=4, minibatch=32,
                                    normalize_advantage=False))
    shares = []
    for i in range(12):
        batch, _ = _quadrant_bandit(160, 48, g)
        ac.act(batch)
        if i == 0:
            assert batch[ac.log_prob_key].abs().max() < 1e-6
        far = ((batch[keys.GOAL][:, 0] - 0.5).abs().amax(-1) > 0.3).float()
        shares.append(float(far.mean()))
        batch["next", "reward"] = far.view(-1, 1, 1)
        upd(batch)
    with torch.no_grad():
        out = ac.policy(batch.clone())
    c = torch.cat([out["concentration1"], out["concentration0"]], -1)[:, 0].mean(0)
    assert 0.55 < shares[0] < 0.72  # uniform: 1 - 0.6^2 = 0.64 of goals are far
    assert sum(shares[-3:]) / 3 > 0.9
    assert bool((c < 0.5).all()), c


def test_frontier_policy_learns_to_prefer_a_slot_feature():
    """Reward 1 for the largest valid frontier, at the proof runs' PPO settings (lr 7e-4,
    raw advantages, 160 samples per update): the slot score, shared by all slots, must
    learn the size feature: the right slot's probability rises from 0.24 (uniform over
    2-8 slots) by more than 0.07 in 10 updates."""
    settings = PPOSettings(lr=7e-4, epochs=4, minibatch=32, normalize_advantage=False)
    start, end = bandit_curve(settings, gap=1.0, noise=0.0, updates=10, every=10)
    assert 0.2 < start < 0.3
    assert end - start > 0.07


def test_right_probability_of_equal_scores_is_one_over_the_valid_slots():
    """With the slot score zeroed every valid slot is equally likely, so the right slot's
    mean probability is the mean of 1 / (valid slots): masked slots must get none."""
    g = torch.Generator().manual_seed(3)
    ac = ActorCritic(PolicySpec(action="frontier", network="semexp", map_size=48))
    torch.nn.init.zeros_(ac.actor.module[0].module.score[-1].weight)
    batch, right = bandit_batch(64, 48, g)
    expected = (1.0 / batch[keys.FRONTIER_MASK][:, 0].sum(-1).float()).mean()
    assert right_probability(ac, batch, right) == pytest.approx(float(expected), abs=1e-6)


def test_bandit_curve_rejects_a_gap_that_is_not_positive_and_a_zero_interval():
    with pytest.raises(ValueError, match="gap=0.0"):
        bandit_curve(PPOSettings(), gap=0.0, noise=1.0, updates=1)
    with pytest.raises(ValueError, match="every=0"):
        bandit_curve(PPOSettings(), gap=1.0, noise=1.0, updates=1, every=0)


@pytest.mark.parametrize("network", ["semexp", "resnet18"])
def test_channels_last_trunk_computes_the_contiguous_features(network, tmp_path):
    """The convolutional trunks run channels-last on contiguous weights; their features
    and gradients are the contiguous layout's up to the summation order, and a saved
    state dict loads into a fresh trunk with the same features."""
    torch.manual_seed(0)
    enc = MapEncoder(network, in_channels=3, map_size=64, pool=2)
    assert all(p.is_contiguous() for p in enc.parameters())  # torch.distributed sends them
    ref = MapEncoder(network, in_channels=3, map_size=64, pool=2)
    ref.load_state_dict(enc.state_dict())
    ref.memory_format = torch.contiguous_format
    obs = torch.randint(0, 256, (4, 3, 64, 64), dtype=torch.uint8)
    args = (obs, torch.tensor([0, 5, 9, 71]), torch.tensor([0, 1, 2, 5]))
    got, want = enc(*args), ref(*args)
    torch.testing.assert_close(got, want, rtol=1e-3, atol=1e-4)
    got.square().sum().backward()
    want.square().sum().backward()
    for (name, a), b in zip(enc.named_parameters(), ref.parameters(), strict=True):
        scale = float(b.grad.abs().max())  # summation order: 1e-3 of the largest gradient
        assert float((a.grad - b.grad).abs().max()) <= 1e-3 * scale + 1e-6, name
    torch.save(enc.state_dict(), tmp_path / "enc.pt")
    fresh = MapEncoder(network, in_channels=3, map_size=64, pool=2)
    fresh.load_state_dict(torch.load(tmp_path / "enc.pt"))
    assert torch.equal(fresh(*args), got)


@pytest.mark.parametrize("pool", [2, 3, 4])
@pytest.mark.parametrize("dtype", [torch.uint8, torch.float32])
def test_max_pooled_is_max_pool2d(pool, dtype):
    g = torch.Generator().manual_seed(pool)
    maps = torch.randint(0, 256, (3, 5, 12 * pool, 12 * pool), generator=g).to(dtype)
    want = F.max_pool2d(maps.float(), pool).to(dtype)
    assert torch.equal(max_pooled(maps, pool), want)
    assert max_pooled(maps, 1) is maps


def test_advantages_reuse_the_following_steps_features():
    """A (2, 4) batch whose next observations are the following step's, except at an
    episode's end (env 0, step 1: a reset follows) and at each row's last step: the trunk
    runs on those 3 next observations only, and the advantages are those of running it
    on all 8."""
    torch.manual_seed(0)
    spec = PolicySpec(action="discrete", **SMALL)
    ac = ActorCritic(spec)
    batch = _fixed_batch(spec, b=2, t=4)
    for key in ac.trunk.in_keys:
        batch["next", key][:, :-1] = batch[key][:, 1:]
    batch["next", keys.MAP_RGB][0, 1] = 0  # the terminal frame, not the reset's
    batch["next", "done"][0, 1] = batch["next", "terminated"][0, 1] = True
    ac.act(batch)
    upd = PPOUpdate(ac, PPOSettings())
    seen = []
    hook = ac.trunk.module.register_forward_hook(
        lambda m, a, out: seen.append(a[0].shape[:-3].numel()))
    got = upd.advantages(batch.clone())
    hook.remove()
    assert seen == [8, 3]
    want = batch.clone()
    with torch.no_grad():
        ac.trunk(want)
        ac.trunk(want["next"])
        upd.gae(want)
    torch.testing.assert_close(got["advantage"], want["advantage"], rtol=1e-5, atol=1e-6)
    torch.testing.assert_close(got["next", keys.HIDDEN], want["next", keys.HIDDEN],
                               rtol=1e-5, atol=1e-6)
