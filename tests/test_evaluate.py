"""torchnav.evaluation.evaluate: records, summary files, resume without double counting."""

import json

import pytest

from torchnav.eval.summary import results_table
from torchnav.evaluation import evaluate
from torchnav.recipe_config import compose_config


def _cfg(out, *overrides):
    return compose_config("evaluate", [
        f"out_dir={out}", "progress=false", "threads=2", "eval.num_envs=2",
        "eval.max_steps=20", "eval.macro_steps=5", *overrides])


def test_evaluate_resumes_to_the_same_table(tmp_path, store):
    fresh = evaluate(_cfg(tmp_path / "fresh", "eval.num_episodes=2"), store)
    part = tmp_path / "resumed"
    evaluate(_cfg(part, "eval.num_episodes=1"), store)  # a run cut short ...
    lines = (part / "episodes.jsonl").read_text().splitlines()
    (part / "episodes.jsonl").write_text(lines[0] + "\n" + lines[0][:20])  # ... mid-write
    resumed = evaluate(_cfg(part, "eval.num_episodes=2"), store)
    assert fresh.summary == resumed.summary and fresh.records == resumed.records
    assert fresh.report.splitlines()[2] == resumed.report.splitlines()[2]  # the table row
    rows = [json.loads(x) for x in (part / "episodes.jsonl").read_text().splitlines()]
    assert sorted(r["episode_index"] for r in rows) == [0, 10]  # one house, then the next
    assert {"failure", "spl", "d_spl", "steps", "path_length", "category"} <= set(rows[0])
    for name in ("summary.md", "summary.csv", "summary.json", "failures.json"):
        assert (part / name).exists()
    shorter = evaluate(_cfg(part, "eval.num_episodes=1"), store)  # 2 stored, 1 asked for
    assert shorter.summary["episodes"] == 1 and [r["episode_index"] for r in
                                                 shorter.records] == [0]
    evaluate(_cfg(part, "eval.num_episodes=2"), store)  # the summary files of both again
    table = results_table([tmp_path / "fresh", part]).splitlines()
    assert len(table) == 4 and table[2] == table[3] == fresh.report.splitlines()[2]
    with pytest.raises(FileNotFoundError, match="nowhere"):
        results_table([tmp_path / "nowhere"])


def test_evaluate_refuses_to_resume_another_config(tmp_path, store):
    evaluate(_cfg(tmp_path, "eval.num_episodes=1"), store)
    with pytest.raises(ValueError, match="policy.name"):
        evaluate(_cfg(tmp_path, "eval.num_episodes=1", "policy=corner"), store)


def test_an_episode_file_evaluates_and_a_bad_one_is_refused_by_name(tmp_path, store):
    import dataclasses

    from torchnav.sim.episodes import load_split, write_split

    mini = load_split("val_mini")
    eps = list(mini.episodes[:2])
    good = tmp_path / "mine.json.gz"
    write_split(good, "mine", eps, {e.scene_id: "" for e in eps})
    cfg = compose_config("evaluate", [f"eval.split={good}", "progress=false", "threads=2",
                                      "eval.num_envs=2", "eval.max_steps=20",
                                      "eval.macro_steps=5"])
    assert cfg.out_dir == "outputs/eval/mine-frontier-gt-m240-all"
    result = evaluate(compose_config("evaluate", [f"eval.split={good}", "progress=false",
                                                  "eval.num_envs=2", "eval.max_steps=20",
                                                  "eval.macro_steps=5",
                                                  f"out_dir={tmp_path}/run"]), store)
    assert [r["episode_id"] for r in result.records] == [e.episode_id for e in eps]
    off = tmp_path / "off.json.gz"
    moved = dataclasses.replace(eps[1], start_position=(-40.0, 0.0, 0.0))
    write_split(off, "off", [eps[0], moved], {e.scene_id: "" for e in eps})
    with pytest.raises(ValueError, match=f"episode '{moved.episode_id}'.*not on navigable"):
        evaluate(compose_config("evaluate", [f"eval.split={off}", f"out_dir={tmp_path}/o"]),
                 store)
    (tmp_path / "broken.json.gz").write_bytes(b"not gzip")
    with pytest.raises(ValueError, match="broken.json.gz: not a valid json.gz"):
        evaluate(compose_config("evaluate", [f"eval.split={tmp_path / 'broken.json.gz'}",
                                             f"out_dir={tmp_path}/b"]), store)
    with pytest.raises(ValueError, match="no such episode file"):
        evaluate(compose_config("evaluate", [f"eval.split={tmp_path / 'none.json.gz'}",
                                             f"out_dir={tmp_path}/n"]), store)


def test_success_rule_and_spl_distance_are_options(tmp_path, store):
    """eval.success_rule=semexp_circle measures each start against SemExp's plain 1 m
    disk (never farther than the geodesic region), eval.spl_distance=object adds 1 m to
    SPL's reference; the run goes to its own folder, and a scene cache of another rule is
    refused by name."""
    base = evaluate(_cfg(tmp_path / "g", "eval.num_episodes=2"), store)
    cfg = compose_config("evaluate", ["progress=false", "threads=2", "eval.num_envs=2",
                                      "eval.max_steps=20", "eval.macro_steps=5",
                                      "eval.num_episodes=2", "eval.success_rule=semexp_circle",
                                      "eval.spl_distance=object"])
    assert cfg.out_dir.endswith("val_mini-frontier-gt-m240-all-semexp_circle-spl_object")
    cfg.out_dir = str(tmp_path / "c")
    alt = evaluate(cfg)
    for a, b in zip(base.records, alt.records, strict=True):
        assert a["episode_id"] == b["episode_id"]
        assert 1.5 <= b["geodesic_distance"] <= a["geodesic_distance"]
        ref = b["geodesic_distance"] + 1.0
        assert b["spl"] == pytest.approx(b["success"] * ref / max(b["path_length"], ref))
    assert any(b["geodesic_distance"] < a["geodesic_distance"]
               for a, b in zip(base.records, alt.records, strict=True))
    with pytest.raises(ValueError, match="eval.success_rule='habitat'"):
        evaluate(_cfg(tmp_path / "h", "eval.success_rule=habitat"), store)


def test_evaluation_and_training_seed_the_numpy_and_python_rngs(tmp_path, store):
    import random

    import numpy as np

    from torchnav.training import PPOTrainer

    def after(before: int, run) -> tuple[float, float]:
        random.seed(before)
        np.random.seed(before)
        run(before)
        return random.random(), float(np.random.rand())

    def evaluation(k):
        evaluate(_cfg(tmp_path / f"e{k}", "eval.num_episodes=1", "eval.num_envs=1"), store)

    def training(k):
        PPOTrainer(compose_config("train_ppo", [
            "network=semexp", "train.num_envs=1", "train.compile=false", "progress=false",
            "threads=1", f"out_dir={tmp_path / f't{k}'}"]), store)

    for run in (evaluation, training):  # what ran before does not leak into the run
        assert after(1, run) == after(2, run)


def test_a_resume_whose_input_file_changed_at_the_same_path_is_refused(tmp_path, store):
    from torchnav.sim.episodes import load_split, write_split

    eps = list(load_split("val_mini").episodes[:2])
    split = tmp_path / "mine.json.gz"
    write_split(split, "mine", eps[:1], {e.scene_id: "" for e in eps})
    run = _cfg(tmp_path / "run", f"eval.split={split}")
    evaluate(run, store)
    stored = json.loads((tmp_path / "run" / "config.json").read_text())
    assert set(stored["input_files"]) == {"eval.split"}
    evaluate(run, store)  # the same file: resumes (nothing left to run)
    write_split(split, "mine", eps[1:], {e.scene_id: "" for e in eps})  # same path, new file
    with pytest.raises(ValueError, match="input_files.eval.split"):
        evaluate(run, store)
    assert len((tmp_path / "run" / "episodes.jsonl").read_text().splitlines()) == 1


def test_a_capped_evaluation_runs_the_first_episodes_handed_out_one_per_house(tmp_path, store):
    from torchnav.sim.episodes import load_split
    from torchnav.study.status import stored_count, wanted_episodes

    result = evaluate(_cfg(tmp_path, "eval.num_episodes=5"), store)  # val_mini: 5 houses
    indices = {r["episode_index"] for r in result.records}
    assert indices == wanted_episodes("val_mini", 5) and len(indices) == 5
    episodes = load_split("val_mini").episodes
    assert len({episodes[i].scene_id for i in indices}) == 5  # not the first house's five
    assert stored_count(tmp_path, wanted_episodes("val_mini", 5)) == 5
    assert stored_count(tmp_path, wanted_episodes("val_mini", 3)) == 3
