"""Run a table of the seed paper's study end to end and write it (docs/study.md).

    python recipes/study.py table=frontier                  # on the held-out test split
    python recipes/study.py table=all jobs=4
    python recipes/study.py table=perception split=val_mini episodes=20   # a quick look
    python recipes/study.py table=policy status=true        # done / partial / missing per row
    python recipes/study.py table=all report=true           # rewrite tables from disk
    python recipes/study.py table=testtime launcher=submitit_slurm \
        launcher_overrides='[hydra.launcher.partition=gpu]'  # on a cluster

Each row is a job of a hydra multirun (conf/study/recipe/study.yaml; the tables are
conf/study/table/*.yaml). A killed study started again skips finished rows and resumes
the unfinished ones. Writes outputs/study/<table>/ and docs/results.md.
"""

from __future__ import annotations

from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from torchnav.recipe_errors import recipe_main
from torchnav.study.launch import check_jobs, launch
from torchnav.study.plan import StudySettings, study_jobs, study_root
from torchnav.study.report import write_report
from torchnav.study.status import pending_jobs, study_status
from torchnav.study.tables import TABLE_DIR, selected_tables

MODES = ("status", "report", "job")  # what the children of a study must not inherit


def settings_of(cfg: DictConfig) -> StudySettings:
    """Return the study settings of the recipe's config."""
    c = OmegaConf.to_container(cfg, resolve=True)
    return StudySettings(c["split"], c["episodes"], tuple(c["eval_overrides"]),
                         tuple(c["train_overrides"]), c["train_frames"],
                         tuple(c["rl_seeds"]), c["out_root"], c["threads"])


@recipe_main(config_path="../conf/study/recipe", config_name="study")
def main(cfg: DictConfig) -> None:
    table_dir = Path(cfg.table_dir) if cfg.table_dir else TABLE_DIR
    tables = selected_tables(cfg.table, table_dir)
    settings = settings_of(cfg)
    jobs = study_jobs(settings, tables)
    if cfg.job is not None:  # one job of the multirun
        from torchnav.study.jobs import run_job
        by_name = {j.name: j for j in jobs}
        if cfg.job not in by_name:
            raise ValueError(f"job={cfg.job!r} is not a job of table={cfg.table}")
        print(run_job(by_name[cfg.job]))
        return
    if cfg.status:
        for s in study_status(settings, tables):
            print(s.line())
        return
    failed = None
    if not cfg.report:
        check_jobs(jobs)
        keep = [o for o in HydraConfig.get().overrides.task if o.split("=")[0] not in MODES]
        args = (keep, cfg.launcher, cfg.jobs, list(cfg.launcher_overrides))
        todo = pending_jobs(settings, tables, jobs)  # finished runs are not started again
        try:
            launch([j.name for j in todo if j.phase == 1], *args)
            launch([j.name for j in todo if j.phase == 2], *args)
        except RuntimeError as e:  # still write what finished
            failed = e
    root = study_root(settings)
    whole = settings.split is None and settings.episodes is None  # the tables as they are
    doc = Path(cfg.results_doc) if whole else root / "results.md"  # a capped run: beside
    readme = Path(cfg.readme) if cfg.readme and whole else None
    write_report(settings, tables, selected_tables("all", table_dir), doc, readme)
    print(f"wrote {root}/<table>/table.md, {root}/findings.md and {doc}")
    if failed is not None:
        raise SystemExit(str(failed))


if __name__ == "__main__":
    main()
