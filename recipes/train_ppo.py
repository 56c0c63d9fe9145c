"""Train a long-term-goal policy with PPO over the macro-step env.

    python recipes/train_ppo.py            # compressed / continuous / ResNet-18 / type 1
    python recipes/train_ppo.py experiment=policy_compressed_discrete_vit_type2
    python recipes/train_ppo.py train.workers=2 train.total_frames=4000 network=semexp
    python recipes/train_ppo.py resume=true                      # continue the run in out_dir

Configuration: conf/train_ppo/ (and conf/stages/), with conf/train_ppo/experiment/ (one
file per row of the study's policy, test-time, PPO-clipping and height-map tables). Writes to
``out_dir``: ``checkpoint.pt`` (resumable), ``policy.pt``, ``logs/scalars/*.csv``,
``curve.png`` and ``config.json``. Evaluate the result with
``python recipes/evaluate.py policy=rl policy.checkpoint=<out_dir>/policy.pt``.
"""

from __future__ import annotations

import torch
from omegaconf import DictConfig

from torchnav.recipe_errors import recipe_main
from torchnav.training import PPOTrainer


@recipe_main(config_path="../conf/train_ppo", config_name="train_ppo")
def main(cfg: DictConfig) -> None:
    torch.set_num_threads(cfg.threads)
    trainer = PPOTrainer(cfg)
    last = trainer.run()
    print(f"{trainer.iteration} iterations, {trainer.frames} frames, {trainer.low_steps} "
          f"low-level steps in {trainer.wall:.0f} s "
          f"({trainer.low_steps / max(trainer.wall, 1e-9):.0f} env-steps/s)")
    print("last evaluation on " + cfg.train.eval_split + ": " +
          ", ".join(f"{k} {v:.3f}" for k, v in last.items()))
    print(f"wrote {cfg.out_dir}/checkpoint.pt, policy.pt, curve.png, logs/")


if __name__ == "__main__":
    main()
