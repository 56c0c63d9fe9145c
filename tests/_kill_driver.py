"""Run an evaluation or a training and SIGKILL it at a named point (not a test module).

    python tests/_kill_driver.py <evaluate|train_ppo> <point> <n> <overrides...>

Points (``n``: the n-th time the point is reached; 0: never, run to the end):

- ``step``: mid-episode, inside the n-th (batched) low-level env step: of an evaluation,
  or of a training's batch collection.
- ``summary``: while writing the summaries: the n-th summary file is half written.
- ``update``: inside an iteration: the n-th batch is collected, the PPO update not run.
- ``save``: inside checkpointing: the n-th checkpoint's temporary file is written, not
  yet renamed over the old one.
- ``iteration``: between iterations, after the n-th checkpoint and learning curve.

The kill is a real ``SIGKILL`` of this process: no handler, no flush, no cleanup.
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path


def _after(n: int):
    calls = [0]

    def hit() -> bool:
        calls[0] += 1
        return calls[0] == n

    return hit


def _kill() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


def main() -> None:
    recipe, point, n, overrides = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
    import torch

    from torchnav import training
    from torchnav.recipe_config import compose_config
    from torchnav.sim.env import ObjectNavEnv

    torch.set_num_threads(1)
    hit = _after(n)
    if point == "step":
        step = ObjectNavEnv._step

        def killing_step(self, td):
            out = step(self, td)
            if hit():
                _kill()
            return out

        ObjectNavEnv._step = killing_step
    elif point == "summary":
        write_text = Path.write_text
        out = Path(compose_config(recipe, overrides).out_dir).resolve()

        def torn_write(self, data, *args, **kwargs):
            if self.parent.resolve() == out and self.name.startswith("summary") and hit():
                write_text(self, data[: len(data) // 2], *args, **kwargs)
                _kill()
            return write_text(self, data, *args, **kwargs)

        Path.write_text = torn_write
    elif point == "update":
        update = training.PPOUpdate.__call__

        def killing_update(self, batch):
            if hit():
                _kill()
            return update(self, batch)

        training.PPOUpdate.__call__ = killing_update
    elif point == "save":
        save = training.save_atomic

        def torn_save(obj, path):
            if hit():
                torch.save(obj, Path(path).with_name(Path(path).name + ".tmp"))
                _kill()
            save(obj, path)

        training.save_atomic = torn_save
    elif point == "iteration":
        curve = training.write_learning_curve

        def killing_curve(*args):
            curve(*args)
            if hit():
                _kill()

        training.write_learning_curve = killing_curve
    elif point != "none":
        raise ValueError(f"point={point!r}; allowed: step, summary, update, save, iteration, "
                         "none")
    cfg = compose_config(recipe, overrides)
    if recipe == "evaluate":
        from torchnav.evaluation import evaluate
        evaluate(cfg)
    else:
        training.PPOTrainer(cfg).run()


if __name__ == "__main__":
    main()
