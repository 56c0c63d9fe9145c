"""``PPOTrainer``: PPO training of a long-term-goal policy over the macro-step env.

One iteration collects ``train.horizon`` goal steps from each of ``train.num_envs``
envs with a TorchRL ``Collector`` (a ``MultiSyncCollector`` over ``train.workers``
processes when > 1), every env starting a fresh episode (``reset_at_each_iter``; the
default horizon of 20 goal steps x 25 low-level steps is one whole 500-step episode),
then runs one :class:`~torchnav.policy.ppo_update.PPOUpdate`. The training envs run the
test-time strategies of ``train.enhance`` (none by default: the study applies them at
evaluation, without retraining); evaluations run those of ``enhance``. It logs, at the
number of high-level frames seen, the losses, the reward, SR / SPL of the episodes that
finished and low-level env-steps per second, through a TorchRL logger (CSV by default,
or TensorBoard), draws ``curve.png``, evaluates on ``train.eval_split`` every
``train.eval_every`` iterations and at the end (0: never), and writes
``checkpoint.pt`` atomically every ``train.checkpoint_every`` iterations and at the
end (``policy.pt`` holds the network alone, for ``recipes/evaluate.py policy=rl``;
``policy_init.pt`` the untrained one).

Resuming (``resume=true``, same configuration) restores the weights, optimizer,
schedule, RNG states and counters. The envs (and, with several workers, each worker's
torch and numpy RNGs) are reseeded from (``seed``, iteration) before each iteration, so
a run killed at any point and resumed repeats the uninterrupted one exactly, with one
worker or several, for every network, action space, observation and reward on CPU
(``tests/test_kill_resume.py``, ``tests/test_kill_resume_rows.py``).

``train.collector=ray`` collects with a ``RayCollector`` over ``train.workers`` Ray actors
instead, on this machine or a cluster (:mod:`torchnav.policy.ray_collector`).

The recipe is ``recipes/train_ppo.py``; configuration: ``conf/train_ppo/``.
"""

from __future__ import annotations

import functools
import json
import math
import time
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDictBase
from torchrl.collectors import Collector, MultiSyncCollector
from torchrl.record.loggers import CSVLogger
from torchrl.weight_update import SharedMemWeightSyncScheme
from tqdm import tqdm

from torchnav import keys
from torchnav.chains import (
    NavigationOptions,
    device_entry,
    navigation_options,
    policy_env,
    policy_spec,
    torch_device,
)
from torchnav.eval.metrics import episode_metrics, spl, summarize
from torchnav.eval.results_store import config_diff, hold_directory
from torchnav.eval.runner import objectnav_env, run_episodes, traces
from torchnav.policy.actor_critic import ActorCritic
from torchnav.policy.checkpoint import (
    check_spec,
    load_weights,
    read_checkpoint,
    rng_state,
    save_atomic,
    seed_all,
    set_rng_state,
    stored_spec,
)
from torchnav.policy.learning_curve import prune_scalars, write_learning_curve
from torchnav.policy.ppo_update import PPOSettings, PPOUpdate
from torchnav.policy.ray_collector import ray_collector
from torchnav.recipe_config import check_config
from torchnav.sim.scene_store import SceneStore

VOLATILE = ("resume", "progress", "threads")  # how a run is watched, not what it computes
TRAINING_STATE = ("update", "rng", "iteration", "frames", "low_steps", "wall")  # to resume


def episode_stats(batch: TensorDictBase) -> dict[str, float]:
    """Return SR, SPL and count of each env's first episode that ended in a collector batch.

    Every env starts a fresh episode with the batch (``reset_at_each_iter``), so its first
    episode is an unbiased draw of the policy. A second episode that starts inside the
    batch is not counted: it would count only if it ended in time, mostly by a quick
    success, and read the training SR higher than an evaluation of the same policy.
    Episodes still running when the batch ends are not counted either.
    """
    nxt = batch["next"]
    done = nxt["done"].reshape(nxt.shape)
    first = done & (done.long().cumsum(-1) == 1)
    n = int(first.sum())
    if not n:
        return {"episodes": 0.0}
    s = nxt[keys.SUCCESS][first]
    ell, p = nxt[keys.START_DISTANCE][first], nxt[keys.PATH_LENGTH][first]
    return {"episodes": float(n), "sr": float(s.float().mean()),
            "spl": float(spl(s, ell, p).mean())}


def training_env_options(cfg: DictConfig) -> tuple[NavigationOptions, dict]:
    """Return the navigation options of one worker's envs PPO trains in (``train``'s
    split, houses, env count, steps and strategies ``train.enhance``; ``cfg``'s
    perception) and the :func:`~torchnav.chains.policy_env` reward keyword arguments."""
    t = cfg.train
    options = navigation_options(cfg, t.split, t.num_envs // t.workers, t.macro_steps,
                                 t.max_steps, enhance=t.enhance, num_scenes=t.num_scenes,
                                 compile=t.compile)
    reward = dict(reward=cfg.reward.kind,
                  reward_options=OmegaConf.to_container(cfg.reward.coefficients))
    return options, reward


class PPOTrainer:
    """Run (or resume) the training ``cfg`` describes; see the module doc.

    Building one checks ``cfg``, builds the actor-critic and its PPO update, and opens
    ``out_dir``: it writes ``config.json`` and ``policy_init.pt`` (the untrained network)
    for a new run, or restores the checkpoint with ``resume=true``; a checkpoint without
    ``resume=true``, a stored run of another configuration, or an ``out_dir`` another
    live process is training in (its write lock), is refused. Training
    starts with :meth:`run`.

    Args:
        cfg: the training config, ``conf/train_ppo/``'s (e.g. from
            :func:`~torchnav.recipe_config.compose_config`), checked by
            :func:`~torchnav.recipe_config.check_config` before anything is written.
        store: a scene cache shared by the in-process envs (the collector's with one
            worker, and the evaluation env); None: each env builds its own.

    Examples:
        >>> import tempfile
        >>> from pathlib import Path
        >>> from torchnav.recipe_config import compose_config
        >>> tiny = ["network=semexp", "train.compile=false", "train.num_envs=2",
        ...         "train.horizon=2", "train.macro_steps=2", "train.max_steps=8",
        ...         "train.num_scenes=1", "train.eval_every=0", "train.total_frames=8",
        ...         "progress=false", "threads=1", f"out_dir={tempfile.mkdtemp()}"]
        >>> trainer = PPOTrainer(compose_config("train_ppo", tiny))
        >>> trainer.frames_per_batch, trainer.iterations, trainer.iteration  # 8 / (2 x 2)
        (4, 2, 0)
        >>> sorted(p.name for p in Path(trainer.cfg.out_dir).iterdir())  # lock: its writer's
        ['config.json', 'lock', 'policy_init.pt']
        >>> other = compose_config("train_ppo", tiny + ["train.horizon=4"])
        >>> PPOTrainer(other)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: out_dir=... (train.horizon: 2 in the stored run, 4 now); use another out_dir
    """

    def __init__(self, cfg: DictConfig, store: SceneStore | None = None):
        check_config(cfg, "train_ppo")
        self.cfg, t = cfg, cfg.train
        self.store = store  # shared scene cache of in-process envs (one worker, evaluation)
        self.out = Path(cfg.out_dir)
        self.spec = policy_spec(cfg)
        self.run_cfg = OmegaConf.to_container(cfg, resolve=True)
        for k in VOLATILE:
            self.run_cfg.pop(k, None)
        self.run_cfg["train"].pop("total_frames")  # a run may be extended
        self.device = torch_device(cfg.device)  # envs (through the options), nets, update
        device_entry(self.run_cfg, self.device)
        self.run_cfg["train"].pop("ray_address", None)  # where it runs, not what it computes
        self.frames_per_batch = t.num_envs * t.horizon
        self.iterations = math.ceil(t.total_frames / self.frames_per_batch)
        seed_all(cfg.seed)
        # eval mode outside the update's loss passes (PPOUpdate): the collection runs the
        # policy as the evaluations do, and moves no BatchNorm statistics
        self.ac = ActorCritic(self.spec, cfg.network.get("weights")).to(self.device).eval()
        self.update = PPOUpdate(self.ac, PPOSettings(**t.ppo), self.iterations)
        self.iteration, self.frames, self.low_steps, self.wall = 0, 0, 0, 0.0
        self.ckpt_path = self.out / "checkpoint.pt"
        self._load_or_start()

    # ------------------------------------------------------------------ state
    def _load_or_start(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        hold_directory(self.out)  # one writer: a second live trainer of out_dir is refused
        saved = self.out / "config.json"
        if self.ckpt_path.exists() and not self.cfg.resume:
            raise ValueError(f"out_dir={str(self.out)!r} holds a training run: pass "
                             "resume=true to continue it, or another out_dir")
        if saved.exists():
            old = json.loads(saved.read_text())
            if old != self.run_cfg:
                diff = "; ".join(config_diff(old, self.run_cfg))
                raise ValueError(f"out_dir={str(self.out)!r} holds a run of another "
                                 f"configuration ({diff}); use another out_dir")
        ckpt = None
        if self.cfg.resume and self.ckpt_path.exists():  # checked before anything is written
            ckpt = read_checkpoint(self.ckpt_path)
            missing = [k for k in TRAINING_STATE if k not in ckpt]
            if missing:
                raise ValueError(f"not a torchnav training checkpoint: {self.ckpt_path} "
                                 f"(no {', '.join(missing)}; a policy.pt holds the network "
                                 "alone and cannot resume a run)")
            check_spec(stored_spec(ckpt, self.ckpt_path), self.spec, self.ckpt_path)
        saved.write_text(json.dumps(self.run_cfg, indent=1))
        if ckpt is not None:
            load_weights(self.ac, ckpt, self.ckpt_path)
            self.update.load_state_dict(ckpt["update"])
            self.iteration, self.frames = ckpt["iteration"], ckpt["frames"]
            self.low_steps, self.wall = ckpt["low_steps"], ckpt["wall"]
            self._rng = ckpt["rng"]
        else:
            self._rng = None
            save_atomic(self._model(), self.out / "policy_init.pt")  # the "before" policy
        prune_scalars(self.out / "logs", self.frames)

    def _model(self) -> dict:
        return {"spec": self.spec.as_dict(), "model": self.ac.state_dict()}

    def _save(self) -> None:
        model = self._model()
        save_atomic({**model, "update": self.update.state_dict(), "rng": rng_state(),
                     "iteration": self.iteration, "frames": self.frames,
                     "low_steps": self.low_steps, "wall": self.wall,
                     "config": self.run_cfg}, self.ckpt_path)
        save_atomic(model, self.out / "policy.pt")

    # ------------------------------------------------------------------ pieces
    def _collector(self):
        t, cfg = self.cfg.train, self.cfg
        options, reward = training_env_options(cfg)
        # slim: batches keep what the policy, the loss and episode_stats read (no frames)
        make_env = functools.partial(policy_env, self.spec, options, **reward, slim=True)
        common = dict(frames_per_batch=self.frames_per_batch, total_frames=-1,
                      reset_at_each_iter=True, auto_register_policy_transforms=False)
        if t.collector == "ray":  # Ray actors, on this machine or a cluster
            return ray_collector(make_env, self.ac.policy, workers=t.workers,
                                 frames_per_batch=self.frames_per_batch,
                                 address=t.ray_address, reset_at_each_iter=True,
                                 auto_register_policy_transforms=False)
        if t.workers == 1:
            return Collector(functools.partial(make_env, store=self.store), self.ac.policy,
                             **common)
        # num_threads: this process keeps its threads for the update (the collector would
        # cut them to threads - workers, for the whole run, though its workers wait while
        # the learner updates); atomic: workers see new weights only once they are sent
        return MultiSyncCollector(
            [make_env] * t.workers, self.ac.policy, num_sub_threads=1,
            num_threads=torch.get_num_threads(),
            weight_sync_schemes={"policy": SharedMemWeightSyncScheme(atomic=True)}, **common)

    def _eval_env(self):
        t = self.cfg.train
        options = navigation_options(self.cfg, t.eval_split, t.eval_num_envs, t.macro_steps,
                                     t.max_steps, compile=t.compile)
        return policy_env(self.spec, options, self.cfg.reward.kind, store=self.store)

    def evaluate(self, env) -> dict[str, float]:
        """Return SR / SPL (and the rest) of the current policy on the eval episodes."""
        source = objectnav_env(env).source
        source.seed(self.cfg.seed)
        n = min(self.cfg.train.eval_episodes, len(source))
        with torch.random.fork_rng():
            torch.manual_seed(self.cfg.seed)
            recs = run_episodes(env, self.ac.act, n, progress=False)
        return {k: float(v) for k, v in summarize(episode_metrics(traces(recs))).items()
                if not k.endswith("_ci")}

    def _logger(self):
        if self.cfg.logger == "tensorboard":
            try:
                from torchrl.record.loggers import TensorboardLogger
                return TensorboardLogger("logs", str(self.out))
            except ImportError as e:
                raise ImportError("logger=tensorboard needs the tensorboard package: "
                                  "pip install tensorboard") from e
        return CSVLogger("logs", str(self.out))

    # ------------------------------------------------------------------ loop
    def run(self) -> dict[str, float]:
        """Train to ``train.total_frames``; return the last evaluation's metrics."""
        t = self.cfg.train
        collector = self._collector()
        eval_env = self._eval_env()
        logger = self._logger()
        if self._rng is not None:
            set_rng_state(self._rng)
        batches = iter(collector)
        bar = tqdm(total=self.iterations, initial=self.iteration, desc="PPO iterations",
                   disable=not self.cfg.progress)
        last: dict[str, float] = {}
        while self.iteration < self.iterations:
            seed = self.cfg.seed + 1000 * self.iteration  # an iteration's draws: (seed, it)
            if isinstance(collector, Collector):
                collector.env.set_seed(seed)
            else:  # each worker's envs, torch and numpy RNGs, between two batches
                collector.set_seed(seed)
            t0 = time.perf_counter()
            batch = next(batches)
            t1 = time.perf_counter()
            stats = self.update(batch)
            collector.update_policy_weights_()
            t2 = time.perf_counter()
            low = int(batch["next", keys.MACRO_STEPS].sum())
            self.iteration += 1
            self.frames += batch.numel()
            self.low_steps += low
            self.wall += t2 - t0
            stats.update({f"train_{k}": v for k, v in episode_stats(batch).items()})
            stats.update(reward=float(batch["next", "reward"].mean()),
                         env_steps_per_s=low / (t2 - t0), collect_s=t1 - t0,
                         update_s=t2 - t1, low_level_steps=float(self.low_steps))
            end = self.iteration == self.iterations
            if t.eval_every and (end or self.iteration % t.eval_every == 0):
                last = self.evaluate(eval_env)
                stats.update({f"eval_{k}": v for k, v in last.items()})
            for k, v in stats.items():
                logger.log_scalar(k, v, step=self.frames)
            if end or self.iteration % t.checkpoint_every == 0:
                self._save()
                write_learning_curve(self.out / "logs", self.out / "curve.png")
            bar.set_postfix(reward=f"{stats['reward']:.3f}",
                            steps_s=f"{stats['env_steps_per_s']:.0f}")
            bar.update(1)
        bar.close()
        collector.shutdown()
        return last

