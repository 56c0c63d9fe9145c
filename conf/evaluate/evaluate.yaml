# recipes/evaluate.py: one evaluation run (this recipe's own tree; detector, mapping and
# enhance come from conf/stages/). Override a group (policy=corner,
# enhance=no_untrap, eval=val, mapping=m480, detector=noisy) or a field (eval.num_envs=16).
defaults:
  - detector: gt
  - mapping: m240
  - policy: frontier
  - enhance: all
  - eval: val_mini
  - _self_
  - override hydra/job_logging: stdout  # no evaluate.log in the working directory

seed: 0
out_dir: outputs/eval/${torchnav_split_name:${eval.split}}-${policy.name}-${detector.name}-${mapping.name}-${enhance.name}${torchnav_rules:${eval.success_rule},${eval.spl_distance}}
progress: true
threads: 2  # torch CPU threads; use 1 when other jobs share the cores
device: cpu  # cpu | cuda | auto (cuda when torch sees a GPU): where the chain and networks run
experiment: null  # not an evaluation option: set only to be told where it belongs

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
