"""Every kind of training the study's RL rows run resumes exactly.

The study trains eight policies (``conf/study/table/{policy,testtime,ppo_clip,height_map}``
name them as ``experiment=<row>``): ViT and ResNet-18 networks; discrete and continuous
actions; standard, compressed and height-map observations; rewards of type 1 and 2; PPO
clip 0.2 and 0.001. With the frontier action space (no study row; SemExp's CNN, the
network of ``tests/test_kill_resume.py``, otherwise) that is every choice that changes
the training's code path. Each runs tiny here (2 envs, 2 iterations of 2 goal steps of 2
low-level steps, one PPO epoch, a 1-layer ViT of width 16, ResNet-18 on a 60 x 60 map, no
compile, no evaluation, one torch thread) and must end, interrupted and resumed, in the
uninterrupted run's final state, bitwise: weights, optimizer and schedule, RNG states
and counters of ``checkpoint.pt`` (all but its wall-clock time) and the logged scalars
(timings aside).

- Between iterations, for every row, in this process: a run stopped by an exception
  right after its first checkpoint (what a kill there leaves on disk), then resumed.
- Inside an iteration, for the discrete ResNet-18 row: a real ``SIGKILL``
  (``tests/_kill_driver.py``) in the middle of the second batch's collection, then the
  resumed run to the end, in a subprocess; it must end as the uninterrupted run in this
  process did (``tests/test_kill_resume.py`` kills SemExp's inside the update, inside
  checkpointing and between iterations, with 1 and 2 workers).

ResNet-18's BatchNorm statistics (saved with the weights) move in the update's loss passes
only: the collection, the one forward pass TorchRL's collector makes when it is built (a
resumed run builds it once more) included, runs in eval mode.

Checked here: CPU, ``train.compile=false``, the local collector (1 worker; 2 workers in
``tests/test_kill_resume.py``). Not checked: ``train.compile=true``, ``collector=ray``
and CUDA, where torch does not promise bitwise-repeatable kernels; there the guarantee is
the restored state (weights, optimizer, schedule, RNG states, counters), not equal weights
at the end.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from torchnav import training
from torchnav.policy.learning_curve import read_scalars
from torchnav.recipe_config import compose_config

ROOT = Path(__file__).resolve().parents[1]
TINY = ["progress=false", "threads=1", "train.num_envs=2", "train.horizon=2",
        "train.macro_steps=2", "train.max_steps=8", "train.num_scenes=1",
        "train.eval_every=0", "train.ppo.epochs=1", "train.ppo.minibatch=2",
        "train.ppo.lr=1e-3", "train.compile=false", "train.total_frames=8",
        "train.checkpoint_every=1"]  # 2 iterations of 4 frames
TINY_NETWORK = {"vit": ["network.vit_layers=1", "network.vit_width=16", "network.vit_heads=2",
                        "network.vit_mlp=32"],
                "resnet18": ["network.pool=4"],  # a 60 x 60 map
                "semexp": []}
ROWS = [  # each training, and what it adds to the kinds the rows before it cover
    "policy_compressed_discrete_resnet18_type2",  # ResNet-18, discrete, compressed, type 2
    "policy_standard_discrete_vit_type2",  # ViT, standard observation
    "policy_compressed_discrete_vit_type1",  # type 1 reward
    "policy_compressed_continuous_vit_type2",  # continuous action
    "ppo_clip_0_2",  # continuous with standard, type 1
    "ppo_clip_0_001",  # PPO clip 0.001
    "height_map",  # height-map observation
    "frontier",  # frontier action space (SemExp's CNN; no study row)
]
TIMING = {"env_steps_per_s", "collect_s", "update_s"}  # wall clock: not repeatable


def _overrides(row: str) -> list[str]:
    choice = ["action=frontier", "network=semexp"] if row == "frontier" else [
        f"experiment={row}"]
    return [*choice, *TINY, *TINY_NETWORK[compose_config("train_ppo", choice).network.name]]


class Stop(Exception):
    """Ends a run where a kill between iterations would."""


def _train(overrides: list[str], store, stop_after: int = 0) -> None:
    cfg = compose_config("train_ppo", overrides)
    if not stop_after:
        training.PPOTrainer(cfg, store).run()
        return
    curve, calls = training.write_learning_curve, [0]

    def stopping_curve(*args):
        curve(*args)
        calls[0] += 1
        if calls[0] == stop_after:
            raise Stop

    training.write_learning_curve = stopping_curve
    try:
        with pytest.raises(Stop):
            training.PPOTrainer(cfg, store).run()
    finally:
        training.write_learning_curve = curve


@pytest.fixture(scope="module")
def one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # as the killed subprocesses run
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory, store, one_thread):
    """``row`` -> the out_dir of its uninterrupted tiny run (run once per module)."""
    done: dict[str, Path] = {}

    def run(row: str) -> Path:
        if row not in done:
            done[row] = tmp_path_factory.mktemp(row)
            _train([*_overrides(row), f"out_dir={done[row]}"], store)
        return done[row]

    return run


def _same(a, b, where: str = "") -> None:
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            _same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{where}[{i}]")
    elif isinstance(a, torch.Tensor):
        assert torch.equal(a, b), where
    else:
        assert a == b, where


def _assert_resumed_exactly(fresh: Path, out: Path) -> None:
    a, b = (torch.load(d / "checkpoint.pt", weights_only=True) for d in (fresh, out))
    for ckpt in (a, b):  # where and how long it ran aside
        del ckpt["wall"], ckpt["config"]["out_dir"]
    _same(a, b, "checkpoint")
    la, lb = read_scalars(fresh / "logs"), read_scalars(out / "logs")
    assert la.keys() == lb.keys() and "loss_objective" in la
    for name in la.keys() - TIMING:
        assert la[name] == lb[name], name
    assert [s for s, _ in lb["reward"]] == [4, 8]  # each iteration logged once


@pytest.mark.parametrize("row", ROWS)
def test_a_study_training_stopped_between_iterations_resumes_exactly(
        tmp_path, store, uninterrupted, row):
    args = [*_overrides(row), "resume=true", f"out_dir={tmp_path}"]
    _train(args, store, stop_after=1)
    assert torch.load(tmp_path / "checkpoint.pt", weights_only=True)["iteration"] == 1
    _train(args, store)
    _assert_resumed_exactly(uninterrupted(row), tmp_path)


def _killed(point: str, n: int, *overrides: str) -> int:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, str(ROOT / "tests" / "_kill_driver.py"),
                           "train_ppo", point, str(n), *overrides], env=env,
                          capture_output=True, timeout=600).returncode


def test_discrete_resnet18_training_sigkilled_inside_iterations_resumes_exactly(
        tmp_path, uninterrupted):
    row = "policy_compressed_discrete_resnet18_type2"
    args = [*_overrides(row), "resume=true", f"out_dir={tmp_path}"]
    # 4 batched env steps an iteration: the 6th is inside the second batch's collection
    assert _killed("step", 6, *args) == -9
    assert torch.load(tmp_path / "checkpoint.pt", weights_only=True)["iteration"] == 1
    assert _killed("none", 0, *args) == 0
    _assert_resumed_exactly(uninterrupted(row), tmp_path)
