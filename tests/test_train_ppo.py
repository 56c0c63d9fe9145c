"""recipes/train_ppo.py: experiment configs, resume, and evaluating the trained policy."""

import json
from pathlib import Path

import pytest
import torch
from hydra.errors import MissingConfigException

from torchnav import keys
from torchnav.chains import NavigationOptions, policy_env, policy_spec
from torchnav.evaluation import evaluate
from torchnav.policy.actor_critic import ActorCritic
from torchnav.policy.learning_curve import read_scalars
from torchnav.policy.ppo_update import PPOUpdate
from torchnav.recipe_config import CONF_DIR, compose_config
from torchnav.training import PPOTrainer, episode_stats

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENTS = sorted(p.stem for p in (CONF_DIR / "train_ppo" / "experiment").glob("*.yaml"))
TINY = ["network=semexp", "progress=false", "train.num_envs=2", "train.horizon=2",
        "train.macro_steps=2", "train.max_steps=8", "train.num_scenes=1",
        "train.eval_episodes=1", "train.eval_num_envs=1", "train.eval_every=100",
        "train.ppo.minibatch=2", "train.ppo.lr=1e-3", "train.compile=false"]


def _cfg(*overrides, name="train_ppo", config_dirs=()):
    return compose_config(name, overrides, config_dirs)


def test_every_study_row_has_an_experiment():
    policy = [e for e in EXPERIMENTS if e.startswith("policy_")]
    testtime = [e for e in EXPERIMENTS if e.startswith("testtime_")]
    assert len(policy) == 5 and len(testtime) == 5
    assert {"ppo_clip_0_2", "ppo_clip_0_001", "height_map", "height_obstacle_map"} <= set(
        EXPERIMENTS)


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_composes_and_builds_its_chain(name, store):
    cfg = _cfg(f"experiment={name}")
    spec = policy_spec(cfg)
    parts = name.split("_")
    if name.startswith("policy_"):  # policy_<obs>_<action>_<network>_<reward>
        assert (spec.obs, spec.action, spec.network, cfg.reward.kind) == tuple(parts[1:])
    if name == "ppo_clip_0_001":
        assert cfg.train.ppo.clip == 0.001
    if name.startswith("testtime_"):
        assert cfg.enhance.name == name.split("_", 2)[2]
    options = NavigationOptions("val_mini", 1, macro_steps=2, untrap=cfg.enhance.untrap,
                                dynamic_goal=cfg.enhance.dynamic_goal,
                                remapping=cfg.enhance.remapping)
    env = policy_env(spec, options, cfg.reward.kind, store=store)
    torch.manual_seed(0)
    td = ActorCritic(spec).act(env.reset())
    assert env.full_action_spec[spec.action_key].is_in(td[spec.action_key])
    assert env.step(td)["next", "reward"].shape == (1, 1)


def test_the_study_experiment_composes_from_its_config_dir():
    study = ROOT / "studies" / "ppo_proof_of_learning" / "conf"
    cfg = _cfg("experiment=proof_of_learning_beta_free", config_dirs=[study])
    spec = policy_spec(cfg)
    assert (spec.network, spec.obs, spec.goal_distribution) == ("semexp", "compressed",
                                                                  "beta_free")
    assert (cfg.train.total_frames, cfg.train.ppo.lr, cfg.train.enhance.untrap) == (8000, 2.5e-3,
                                                                                   False)


def test_unknown_experiment_names_the_group():
    with pytest.raises(MissingConfigException, match="experiment"):
        _cfg("experiment=no_such_row")


def test_episode_stats_count_each_envs_first_episode():
    from tensordict import TensorDict
    # env 0: fails at t=1; env 1: fails at t=0, then a quick success at t=2 (not counted)
    done = torch.tensor([[False, True, False], [True, False, True]])
    success = torch.tensor([[0, 0, 0], [0, 0, 1]]).bool()
    nxt = TensorDict({"done": done[..., None], keys.SUCCESS: success,
                      keys.START_DISTANCE: torch.tensor([[1.0, 2.0, 1.0], [3.0, 1.0, 2.0]]),
                      keys.PATH_LENGTH: torch.tensor([[9.0, 4.0, 1.0], [5.0, 1.0, 2.0]])},
                     [2, 3])
    assert episode_stats(TensorDict({"next": nxt}, [2, 3])) == {
        "episodes": 2.0, "sr": 0.0, "spl": 0.0}
    success[0, 1] = True  # env 0's first episode succeeds: SPL = 2 / max(4, 2)
    assert episode_stats(TensorDict({"next": nxt}, [2, 3])) == {
        "episodes": 2.0, "sr": 0.5, "spl": pytest.approx(0.25)}


def test_training_envs_run_train_enhance_and_evaluations_enhance(tmp_path, store,
                                                                 monkeypatch):
    import torchnav.training as trainer
    made = []

    def recording_env(spec, options, *args, **kwargs):
        made.append((options.split, options.untrap, options.dynamic_goal, options.remapping))
        return policy_env(spec, options, *args, **kwargs)

    monkeypatch.setattr(trainer, "policy_env", recording_env)
    run = PPOTrainer(_cfg(*TINY, "enhance=all", f"out_dir={tmp_path}"), store)
    run._collector().shutdown()
    run._eval_env()
    assert made == [("train", False, False, False), ("val_mini", True, True, True)]
    made.clear()  # a run may train with the strategies on, as runs 1-4 of issue 5 did
    PPOTrainer(_cfg(*TINY, "enhance=none", "train.enhance.dynamic_goal=true",
                    f"out_dir={tmp_path / 'b'}"), store)._collector().shutdown()
    assert made == [("train", False, True, False)]


def test_resume_repeats_the_uninterrupted_run(tmp_path, store):
    full = PPOTrainer(_cfg(*TINY, "train.total_frames=8", f"out_dir={tmp_path / 'a'}"), store)
    full.run()
    part = tmp_path / "b"
    PPOTrainer(_cfg(*TINY, "train.total_frames=4", f"out_dir={part}"), store).run()
    with pytest.raises(ValueError, match="resume=true"):
        PPOTrainer(_cfg(*TINY, "train.total_frames=8", f"out_dir={part}"), store)
    resumed = PPOTrainer(_cfg(*TINY, "train.total_frames=8", "resume=true",
                              f"out_dir={part}"), store)
    assert (resumed.iteration, resumed.frames) == (1, 4)
    resumed.run()
    assert (resumed.iteration, resumed.frames) == (2, 8)
    a = torch.load(tmp_path / "a" / "policy.pt")["model"]
    b = torch.load(part / "policy.pt")["model"]
    assert all(torch.equal(a[k], b[k]) for k in a)
    la, lb = read_scalars(tmp_path / "a" / "logs"), read_scalars(part / "logs")
    for name in ("reward", "loss_objective", "low_level_steps"):
        assert la[name] == lb[name] and [s for s, _ in la[name]] == [4, 8]
    assert (part / "curve.png").stat().st_size > 0
    with pytest.raises(ValueError, match="train.ppo.clip"):
        PPOTrainer(_cfg(*TINY, "train.total_frames=8", "resume=true", "train.ppo.clip=0.1",
                        f"out_dir={part}"), store)


def test_batchnorm_collects_with_running_statistics_and_learns_in_the_update(tmp_path, store,
                                                                              monkeypatch):
    """ResNet-18's BatchNorm: the collection runs the policy as the evaluations do (eval
    mode, no statistics moved); only the update's loss passes (train mode) move them."""
    cfg = _cfg(*TINY[1:], "network=resnet18", "network.pool=4", "train.eval_every=0",
               "train.total_frames=4", f"out_dir={tmp_path}")
    trainer = PPOTrainer(cfg, store)

    def stats():
        return [b.clone() for n, b in trainer.ac.named_buffers() if "running" in n]

    start, seen = stats(), []
    update = PPOUpdate.__call__

    def watched(self, batch):
        seen.append((self.ac.training, all(map(torch.equal, stats(), start))))
        out = update(self, batch)
        seen.append((self.ac.training, all(map(torch.equal, stats(), start))))
        return out

    monkeypatch.setattr(PPOUpdate, "__call__", watched)
    trainer.run()
    assert seen == [(False, True), (False, False)]  # eval mode around; moved by the update


def test_a_run_another_live_process_trains_is_refused(tmp_path, store):
    import subprocess
    import sys

    holder = subprocess.Popen(  # what a running trainer of tmp_path holds: its write lock
        [sys.executable, "-c", "import time\nfrom pathlib import Path\nfrom "
         "torchnav.eval.results_store import hold_directory\n"
         f"hold_directory(Path({str(tmp_path)!r}))\nprint('held', flush=True)\n"
         "time.sleep(60)"], stdout=subprocess.PIPE, text=True)
    cfg = _cfg(*TINY, "train.total_frames=4", "resume=true", f"out_dir={tmp_path}")
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(ValueError, match="being written by another running process"):
            PPOTrainer(cfg, store)
    finally:
        holder.kill()
        holder.wait()
    assert not (tmp_path / "config.json").exists()  # refused before anything was written
    PPOTrainer(cfg, store)  # free once it ended


def test_trained_policy_evaluates_with_the_evaluate_recipe(tmp_path, store):
    out = tmp_path / "run"
    PPOTrainer(_cfg(*TINY, "action=discrete", "train.total_frames=4", f"out_dir={out}"),
               store).run()
    cfg = _cfg("policy=rl", f"policy.checkpoint={out / 'policy.pt'}", f"out_dir={tmp_path}/ev",
               "progress=false", "eval.num_envs=2", "eval.num_episodes=2", "eval.max_steps=20",
               "eval.macro_steps=5", name="evaluate")
    report = evaluate(cfg, store).report
    assert "rl / gt / m240 / all / val_mini | 2 |" in report
    rows = [json.loads(x) for x in (tmp_path / "ev" / "episodes.jsonl").read_text().split("\n")
            if x]
    assert len(rows) == 2
    with pytest.raises(ValueError, match="policy.checkpoint"):
        evaluate(_cfg("policy=rl", f"out_dir={tmp_path}/ev2", name="evaluate"), store)
    with pytest.raises(ValueError, match="map_size"):
        evaluate(_cfg("policy=rl", f"policy.checkpoint={out / 'policy.pt'}", "mapping=m480",
                      f"out_dir={tmp_path}/ev3", name="evaluate"), store)


def test_two_workers_train_and_log(tmp_path):
    out = tmp_path / "two"
    PPOTrainer(_cfg(*TINY, "train.workers=2", "train.total_frames=8", f"out_dir={out}")).run()
    logs = read_scalars(out / "logs")
    assert [f for f, _ in logs["low_level_steps"]] == [4, 8]  # 2 envs x horizon 2, twice
    assert logs["low_level_steps"][-1][1] > logs["low_level_steps"][0][1] > 0


def test_two_workers_leave_the_learner_its_threads(tmp_path, monkeypatch):
    """The update runs on this process's threads (MultiSyncCollector cuts them to
    threads - workers unless told otherwise)."""
    seen = []
    call = PPOUpdate.__call__
    monkeypatch.setattr(PPOUpdate, "__call__", lambda self, batch: seen.append(
        torch.get_num_threads()) or call(self, batch))
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        PPOTrainer(_cfg(*TINY, "train.workers=2", "train.total_frames=4",
                        f"out_dir={tmp_path / 'two'}")).run()
    finally:
        torch.set_num_threads(before)
    assert seen == [2]
