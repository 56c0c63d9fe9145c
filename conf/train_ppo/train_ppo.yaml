# recipes/train_ppo.py: PPO training of a long-term-goal policy. Pick a study row with
# experiment=<name> (conf/train_ppo/experiment/), or override groups: obs=standard action=discrete
# network=vit reward=type2, and fields: train.total_frames=2000 train.workers=2.
defaults:
  - obs: compressed
  - action: continuous
  - network: resnet18
  - reward: type1
  - detector: gt
  - mapping: m240
  - enhance: all
  - train: default
  - _self_
  - experiment: null  # a study row of conf/train_ppo/experiment/
  - override hydra/job_logging: stdout  # no train_ppo.log in the working directory

seed: 0
experiment_name: ${obs.name}-${action.name}-${network.name}-${reward.kind}
out_dir: outputs/train/${experiment_name}
resume: false  # true: continue the run in out_dir where its last checkpoint stopped
logger: csv  # csv | tensorboard
progress: true
threads: 2  # torch CPU threads; use 1 when other jobs share the cores
device: cpu  # cpu | cuda | auto (cuda when torch sees a GPU): where the chain and networks run

hydra:
  searchpath:  # the stage groups shared with the other recipe
    - file://${torchnav_conf:stages}
  run:
    dir: .
  sweep:  # --multirun: under outputs/, not in the working directory
    dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  output_subdir: null
  help:  # lists the stage groups too (they come through the search path)
    template: |
      ${hydra.help.header}
      == Configuration groups ==
      Compose your configuration from those groups (group=option)

      $APP_CONFIG_GROUPS
      ${torchnav_groups:stages}

      == Config ==
      Override anything in the config (foo.bar=value)

      $CONFIG

      ${hydra.help.footer}
