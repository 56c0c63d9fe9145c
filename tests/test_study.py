"""The study's library: tables, jobs, status, the table writer, the findings judge, the
transcribed paper figures and bad input, on hand-made records (the failure analysis:
tests/test_study_failures.py)."""

import json
import re
import shutil
from pathlib import Path

import pytest
import torch

from torchnav.sim.house import GENERATOR_VERSION
from torchnav.study.findings import (
    Comparison,
    finding_verdict,
    findings_markdown,
    judge_comparison,
    load_findings,
    parse_findings,
)
from torchnav.study.jobs import run_job
from torchnav.study.launch import check_jobs
from torchnav.study.paper_values import paper_value, paper_values
from torchnav.study.plan import Job, StudySettings, study_jobs
from torchnav.study.row_results import contrast, load_row
from torchnav.study.status import row_status
from torchnav.study.table_writer import table_rows, write_table
from torchnav.study.tables import load_table, parse_table, selected_tables, table_names

SEED = Path("/work/shared/seed/000_6fcfdaf0588b76a9.txt")
KEYS = ("success", "spl", "dts", "d_success", "d_spl", "d_dts")


def write_run(directory: Path, success: list[int], spl: list[float] | None = None,
              houses: list[str] | None = None, failures: list[str] | None = None) -> Path:
    """Write a run folder holding one record per episode (SR = D-SR, SPL = D-SPL)."""
    directory.mkdir(parents=True)
    spl = spl or [0.5 * s for s in success]
    houses = houses or [f"h{i % 2}" for i in range(len(success))]
    failures = failures or ["success" if s else "stuck" for s in success]
    lines = []
    for i, s in enumerate(success):
        rec = dict(episode_index=i, scene_id=houses[i], failure=failures[i], success=float(s),
                   spl=spl[i], dts=0.0 if s else 2.0, d_success=float(s), d_spl=spl[i],
                   d_dts=0.0 if s else 2.0)
        lines.append(json.dumps(rec))
    (directory / "episodes.jsonl").write_text("\n".join(lines) + "\n")
    return directory


# ------------------------------------------------------------------ tables and jobs
def test_every_table_of_the_paper_has_a_file_and_its_rows_compose():
    assert set(table_names()) == {"perception", "policy", "testtime", "frontier", "ppo_clip",
                                  "height_map", "multifloor"}
    jobs = study_jobs(StudySettings(split="val_mini"), selected_tables("all"))
    trains = [j for j in jobs if j.recipe == "train_ppo"]
    # the policy, test-time and multi-floor tables share their continuous policy's training
    assert len(trains) == len({j.out_dir for j in trains}) == 8
    check_jobs([j for j in jobs if j.table in ("frontier", "ppo_clip")])


def test_a_row_needing_a_checkpoint_is_not_run_and_says_so(tmp_path, monkeypatch):
    table = load_table("perception")
    monkeypatch.chdir(tmp_path)  # the rows' files are relative: none is here
    settings = StudySettings(split="val_mini", out_root=str(tmp_path))
    names = {j.row for j in study_jobs(settings, [table])}
    assert "c_gt_480_aug" in names and "c_learned_a_480_aug" not in names
    status = row_status(settings, table, table.rows["c_learned_a_480_aug"])
    assert status.state == "needs outputs/detector_A.pt (missing)"
    assert row_status(settings, table, table.rows["c_gt_480_aug"]).state == "missing"


def test_unknown_table_and_bad_row_fields_are_named():
    with pytest.raises(ValueError, match=r"table='perceptoin'; allowed: .* did you mean "
                                         r"'perception'"):
        load_table("perceptoin")
    with pytest.raises(ValueError, match="table t, row r: unknown field 'evl'"):
        parse_table("t", {"reference": "r", "rows": {"r": {"eval": [], "evl": []}}})
    with pytest.raises(ValueError, match="reference row 'x' is not a row"):
        parse_table("t", {"reference": "x", "rows": {"r": {"eval": []}}})


def test_an_unknown_row_override_is_named_before_anything_runs(tmp_path):
    table = parse_table("t", {"reference": "r", "rows": {"r": {"eval": ["polcy=corner"]}}})
    jobs = study_jobs(StudySettings(split="val_mini", out_root=str(tmp_path)), [table])
    with pytest.raises(ValueError, match=r"table t, row r \(eval.t.r.s0\).*polcy"):
        check_jobs(jobs)
    assert not tmp_path.exists() or not any(tmp_path.iterdir())


def test_a_folder_of_another_benchmark_version_is_refused_and_kept(tmp_path):
    table = load_table("frontier")
    jobs = study_jobs(StudySettings(split="val_mini", out_root=str(tmp_path)), [table])
    old = write_run(jobs[0].out_dir, [1, 0])
    (old / "config.json").write_text(json.dumps({"benchmark_version": GENERATOR_VERSION - 1}))
    before = (old / "episodes.jsonl").read_text()
    with pytest.raises(ValueError, match=f"{re.escape(str(old))} holds results of benchmark "
                                         f"version {GENERATOR_VERSION - 1}"):
        check_jobs(jobs)
    assert (old / "episodes.jsonl").read_text() == before


TINY_TRAIN = ("network=semexp", "train.compile=false", "train.num_envs=2", "train.horizon=2",
              "train.macro_steps=2", "train.max_steps=8", "train.num_scenes=1",
              "train.eval_every=0", "progress=false", "threads=1")


def test_an_unfinished_training_is_resumed_and_a_finished_one_reused(tmp_path):
    def job(frames):
        return Job("train.x", "train_ppo", (*TINY_TRAIN, f"train.total_frames={frames}",
                                            f"out_dir={tmp_path}"), tmp_path, 1)
    assert run_job(job(4)).endswith("trained iterations 0..1 of 1")
    init = (tmp_path / "policy_init.pt").read_bytes()
    # the same folder with a budget of 2 iterations: one is done, so it resumes there
    assert run_job(job(8)).endswith("trained iterations 1..2 of 2")
    assert run_job(job(8)).endswith("finished checkpoint reused (2 iterations)")
    assert (tmp_path / "policy_init.pt").read_bytes() == init  # the untrained start is kept


# ------------------------------------------------------------------ the table writer
def test_table_writer_against_hand_computed_records(tmp_path):
    table = parse_table("t", {"title": "T", "paper_table": "A3", "reference": "ref", "rows": {
        "ref": {"eval": [], "paper": "Default"},
        "other": {"eval": [], "paper": "Nearest", "train": []}}})
    ref = load_row([write_run(tmp_path / "ref", [1, 1, 0, 1])], range(4))
    # two seeds of the other row, pooled per episode: means 0.5, 1, 0, 0.5
    other = load_row([write_run(tmp_path / "o0", [1, 1, 0, 0]),
                      write_run(tmp_path / "o1", [0, 1, 0, 1])], range(4))
    init = load_row([write_run(tmp_path / "i0", [0, 0, 0, 0])], range(4))
    rows = table_rows(table, {"ref": ref, "other": other}, {"other": init}, {})
    r = {x["row"]: x for x in rows}
    assert r["ref"]["SR"] == pytest.approx(0.75) and r["other"]["SR"] == pytest.approx(0.5)
    assert r["other"]["paper_SR"] == 66.8 and r["ref"]["paper_SPL"] == 40.3
    d = r["other"]["vs_ref_SR"]  # per episode: -0.5, 0, 0, -0.5
    assert d["mean"] == pytest.approx(-0.25) and (d["won"], d["lost"]) == (0, 2)
    assert d["p"] is None  # two seeds' means against one run: no fair sign test
    same_runs = table_rows(table, {"ref": load_row([tmp_path / "ref", tmp_path / "ref"],
                                                   range(4)), "other": other}, {}, {})
    assert same_runs[1]["vs_ref_SR"]["p"] == 0.5  # two-sided sign test of 0 against 2
    normal = contrast([(1.0, other), (-1.0, ref)], "success")["ci"]
    assert normal == pytest.approx(1.96 * 0.288675 / 2, abs=1e-5)
    assert d["ci"] == pytest.approx(3 / 4)  # 4 episodes: the rule of three's floor is wider
    assert r["other"]["learning_SR"]["mean"] == pytest.approx(0.5)
    md = write_table(table, rows, "rule X", tmp_path / "out")
    assert "| other |  | 4 | 50.0 ±" in md and "[66.8]" in md and "-25.0 ±" in md
    assert "(p n/a)" in md
    assert "rule X" in md and (tmp_path / "out" / "table.csv").read_text().count("\n") == 3


def test_a_row_or_difference_of_tied_episodes_gets_the_rule_of_three_interval(tmp_path):
    table = parse_table("t", {"title": "T", "paper_table": "A3", "reference": "ref", "rows": {
        "ref": {"eval": [], "paper": "Default"}, "other": {"eval": [], "paper": "Nearest"}}})
    ref = load_row([write_run(tmp_path / "ref", [1] * 50)], range(50))  # 50 of 50 succeed
    other = load_row([write_run(tmp_path / "o", [1] * 50)], range(50))
    r = {x["row"]: x for x in table_rows(table, {"ref": ref, "other": other}, {}, {})}
    assert r["ref"]["SR"] == 1.0 and r["ref"]["SR_ci"] == pytest.approx(3 / 50)  # not 0
    assert r["ref"]["SR_ci_house"] == pytest.approx(3 / 50)
    assert r["ref"]["DTS_ci"] == 0.0  # metres: no floor
    assert r["ref"]["SPL_ci"] == pytest.approx(3 / 50)  # SPL 0.5 on every episode
    d = r["other"]["vs_ref_SR"]
    assert d["mean"] == 0.0 and d["ci"] == pytest.approx(3 / 50)
    md = write_table(table, list(r.values()), "rule", tmp_path / "out")
    assert "| ref |  | 50 | 100.0 ±6.0/6.0 [" in md and "+0.0 ±6.0/6.0" in md


def test_a_detector_row_shows_the_quality_written_beside_its_checkpoint(tmp_path):
    from torchnav.perception.detector_quality import write_quality
    from torchnav.perception.learned_detector import LABELS

    rated, unrated = tmp_path / "a.pt", tmp_path / "b.pt"
    iou = torch.zeros(len(LABELS))
    iou[1] = 0.5  # couch
    write_quality(rated, "a.pt: test", {"miou": torch.tensor(0.25), "iou": iou})
    table = parse_table("t", {"title": "T", "paper_table": "1", "reference": "gt", "rows": {
        "gt": {"eval": ["detector=gt"]},
        "a": {"eval": ["detector=learned", f"detector.options.checkpoint={rated}"],
              "label": "A"},
        "a2": {"eval": ["detector=learned", f"detector.options.checkpoint={rated}",
                        "+detector.options.score_threshold=0.5"], "label": "A2"},
        "b": {"eval": ["detector=learned", f"detector.options.checkpoint={unrated}"],
              "label": "B"}}})
    rows = table_rows(table, {}, {}, {})
    assert "detector_quality" not in rows[0]
    md = write_table(table, rows, "rule", tmp_path / "out")
    assert (f"- `{rated}` (A, A2 [with score_threshold=0.5: not the measured setting]): a.pt: "
            "test: val mIoU 0.250; IoU of the goal categories: chair 0.00, couch 0.50, "
            "potted plant 0.00") in md  # once per checkpoint, naming the rows' other options
    assert (f"- `{unrated}` (B): not measured (python recipes/detector_quality.py "
            f"--checkpoint {unrated}") in md


def test_a_row_sharing_no_episode_with_its_reference_is_written_as_such(tmp_path):
    table = parse_table("t", {"title": "T", "paper_table": "A3", "reference": "ref", "rows": {
        "ref": {"eval": [], "paper": "Default"}, "other": {"eval": [], "paper": "Nearest"}}})
    ref = load_row([write_run(tmp_path / "ref", [1, 0])], range(2))
    other = load_row([write_run(tmp_path / "o", [1, 1, 0, 1])], range(2, 4))  # episodes 2, 3
    r = {x["row"]: x for x in table_rows(table, {"ref": ref, "other": other}, {}, {})}
    assert r["other"]["SR"] == pytest.approx(0.5) and r["other"]["vs_ref_SR"] == {"episodes": 0}
    md = write_table(table, list(r.values()), "rule", tmp_path / "out")
    assert md.count("no shared episode") == 2  # its SR and SPL differences


def test_a_report_of_rows_sharing_no_episode_is_written(tmp_path):
    from torchnav.study.plan import run_dirs
    from torchnav.study.report import write_report

    table = parse_table("t", {"title": "T", "reference": "ref", "rows": {
        "ref": {"eval": ["policy=frontier"]}, "other": {"eval": ["policy=corner"]}}})
    settings = StudySettings(split="val_mini", out_root=str(tmp_path / "study"))
    for name, first in (("ref", 0), ("other", 2)):  # episodes 0, 1 and 2, 3
        path = write_run(run_dirs(settings, table, table.rows[name])[0], [1, 0]) / "episodes.jsonl"
        records = [json.loads(x) for x in path.read_text().splitlines()]
        path.write_text("".join(json.dumps({**r, "episode_index": first + i}) + "\n"
                                for i, r in enumerate(records)))
    doc = tmp_path / "docs" / "results.md"
    write_report(settings, [table], [table], doc)  # before: contrast's ValueError
    text = (tmp_path / "study_val_mini" / "t" / "table.md").read_text()
    assert text.count("no shared episode") == 2 and "results_forest.png" not in doc.read_text()

# ------------------------------------------------------------------ the findings judge
def rows_for_findings(tmp_path: Path) -> dict:
    a = [1] * 40
    b = [0] * 40
    mixed = [1, 0] * 20
    return {"t/a": load_row([write_run(tmp_path / "a", a)], range(40)),
            "t/b": load_row([write_run(tmp_path / "b", b)], range(40)),
            "t/m": load_row([write_run(tmp_path / "m", mixed)], range(40)),
            "t/m2": load_row([write_run(tmp_path / "m2", mixed[1:] + [1])], range(40))}


def test_findings_judge_reproduced_contradicted_inconclusive(tmp_path):
    rows = rows_for_findings(tmp_path)
    up = judge_comparison(Comparison(("t/a",), ("t/b",), "SR", 1), rows)
    assert up["verdict"] == "reproduced" and up["mean"] == pytest.approx(1.0)
    down = judge_comparison(Comparison(("t/b",), ("t/a",), "SR", 1), rows)
    assert down["verdict"] == "contradicted" and (down["won"], down["lost"]) == (0, 40)
    # m and m2 disagree on every episode, 20 each way: mean 0, wide interval
    tie = judge_comparison(Comparison(("t/m",), ("t/m2",), "SR", 1), rows)
    assert tie["verdict"] == "inconclusive" and tie["p"] == 1.0
    # identical rows: their interval is 0, but 40 tied episodes bound the difference only
    # to +-3/40 (rule of three): not within 0.02; 400 tied episodes would be
    same = judge_comparison(Comparison(("t/m",), ("t/m",), "SR", 0, 0.02), rows)
    assert same["ci"] == 0.0 and same["ci_floor"] == pytest.approx(3 / 40)
    assert same["verdict"] == "inconclusive"
    many = load_row([write_run(tmp_path / "many", [1, 0] * 200)], range(400))
    alike = judge_comparison(Comparison(("t/x",), ("t/x",), "SR", 0, 0.02), {"t/x": many})
    assert alike["verdict"] == "reproduced"
    assert "at least ± 0.075 by the rule of three" in findings_markdown(
        [{"id": "z", "claim": "c", "verdict": "inconclusive", "tests": [same]}])
    b_only = load_row([write_run(tmp_path / "late", [1] * 80)], range(40, 80))
    apart = judge_comparison(Comparison(("t/a",), ("t/late",), "SR", 1),
                             {**rows, "t/late": b_only})
    assert apart["verdict"] == "not run" and apart["reason"] == "no shared episode"
    far = judge_comparison(Comparison(("t/a",), ("t/b",), "SR", 0, 0.02), rows)
    assert far["verdict"] == "contradicted"
    gone = judge_comparison(Comparison(("t/a",), ("t/zzz",), "SR", 1), rows)
    assert gone["verdict"] == "not run" and gone["missing"] == ["t/zzz"]
    # an interaction: (a - b) - (m - m) = 1 on every episode
    inter = judge_comparison(Comparison(("t/a", "t/m"), ("t/b", "t/m"), "SR", 1), rows)
    assert inter["mean"] == pytest.approx(1.0) and inter["verdict"] == "reproduced"
    assert finding_verdict(["reproduced", "not run"]) == "inconclusive"
    assert finding_verdict(["reproduced", "contradicted"]) == "contradicted"
    assert finding_verdict(["not run"]) == "not run"


def test_findings_spec_names_real_rows_and_covers_a_to_k():
    findings = load_findings()
    assert [f.id for f in findings][:11] == list("abcdefghijk")
    known = {f"{t.name}/{r}" for t in selected_tables("all") for r in t.rows}
    named = {r for f in findings for c in f.tests for r in (*c.plus, *c.minus)}
    assert named <= known, named - known
    with pytest.raises(ValueError, match="metric='SRR'; allowed"):
        parse_findings([{"id": "x", "claim": "", "tests": [
            {"plus": ["a"], "minus": ["b"], "metric": "SRR", "sign": 1}]}])


# ------------------------------------------------------------------ the paper's figures
@pytest.mark.parametrize(("table", "row", "metric", "value"), [
    ("1", "F FT-MRCNN 480 aug", "SR", 79.9), ("1", "C MRCNN 480 aug", "D-DTS", 1.641),
    ("2", "Compressed Discrete CNN Type 2", "D-SPL", 40.5),
    ("3", "Discrete all", "SPL", 47.5), ("A3", "Farthest", "SR", 58.7),
    ("A4", "0.001", "D-SPL", 41.7), ("A5", "With Height Map", "SR", 75.1)])
def test_transcribed_paper_figures_spot_checked(table, row, metric, value):
    assert paper_value(table, row, metric) == value


@pytest.mark.skipif(not SEED.exists(), reason="the seed paper's text is not on this machine")
def test_table1_and_table2_rows_appear_in_the_seed_text():
    text = SEED.read_text()
    for name, m in paper_values()["2"].items():
        cells = " & ".join(f"{m[c]:.1f}" if c not in ("DTS", "D-DTS") else f"{m[c]:.3f}"
                           for c in ("SR", "SPL", "DTS", "D-SR", "D-SPL", "D-DTS"))
        assert cells in text, name
    assert "F & FT-MRCNN   & 480 & \\ding{51} & 79.9 & 45.8 & 0.892 & 57.2 & 39.7 & 1.714" in text
    assert paper_values()["1"]["F FT-MRCNN 480 aug"]["D-DTS"] == 1.714


def test_a_report_before_any_comparable_row_writes_its_pages_without_a_forest(tmp_path):
    from torchnav.study.report import write_report

    doc = tmp_path / "docs" / "results.md"
    every = selected_tables("all")
    write_report(StudySettings(out_root=str(tmp_path / "study")), [load_table("testtime")],
                 every, doc)
    text = doc.read_text()
    assert "**(h) Each test-time strategy helps" in text and "results_forest.png" not in text
    assert not (tmp_path / "study" / "forest.png").exists()
    assert (tmp_path / "study" / "testtime" / "table.md").exists()


def test_rows_with_a_dose_are_drawn_as_a_curve_in_the_results(tmp_path):
    from torchnav.study.dose_response import dose_curves
    from torchnav.study.plan import run_dirs
    from torchnav.study.report import table_data, write_report

    table = parse_table("d", {"title": "D", "reference": "gt",
                              "dose_axes": {"miss": "miss rate", "fp": "false positives"},
                              "rows": {
        "gt": {"eval": ["detector=gt"]},
        **{name: {"eval": ["detector=noisy", f"+detector.options.noise.miss_rate={x}"],
                  "dose": ["miss", "Corner", x]}
           for name, x in (("lo", 0.05), ("hi", 0.4), ("mid", 0.2))},
        "fp": {"eval": ["detector=noisy", "+detector.options.noise.false_positive_rate=0.3"],
               "dose": ["fp", "Corner", 0.3]}}})
    settings = StudySettings(split="val_mini", out_root=str(tmp_path / "study"))
    for name, success in (("gt", [1] * 10), ("lo", [1] * 8 + [0] * 2), ("hi", [1, 0] * 5),
                          ("fp", [1] * 3 + [0] * 7)):
        write_run(run_dirs(settings, table, table.rows[name])[0], success)
    doc = tmp_path / "docs" / "results.md"
    write_report(settings, [table], [table], doc)  # mid has not run: no point of its own
    assert (tmp_path / "study_val_mini" / "d" / "dose_response.png").exists()
    assert "![Dose-response of D](results_dose_d.png)" in doc.read_text()
    assert (tmp_path / "docs" / "results_dose_d.png").stat().st_size > 1000
    entries = table_rows(table, *table_data(settings, table), {})
    curves = dose_curves(entries, {n: r.dose for n, r in table.rows.items()})
    assert [(x, r["SR"]) for x, r in curves["miss"]["Corner"]] == [(0.05, 0.8), (0.4, 0.5)]
    assert [(x, r["SR"]) for x, r in curves["fp"]["Corner"]] == [(0.3, 0.3)]
    assert table.rows["gt"].dose == () and table.rows["fp"].dose == (("fp", "Corner", 0.3),)
    both = parse_table("d", {"reference": "a", "dose_axes": {"m": "m", "f": "f"}, "rows": {
        "a": {"eval": [], "dose": [["m", "C", 0.1], ["f", "C", 0.02]]}}})
    assert both.rows["a"].dose == (("m", "C", 0.1), ("f", "C", 0.02))
    with pytest.raises(ValueError, match="dose must be"):
        parse_table("d", {"reference": "a", "dose_axes": {"m": "m"},
                          "rows": {"a": {"eval": [], "dose": ["C", 0.1]}}})  # no axis
    with pytest.raises(ValueError, match="dose axis 'fp' is not one of the table's"):
        parse_table("d", {"reference": "a", "dose_axes": {"m": "m"},
                          "rows": {"a": {"eval": [], "dose": ["fp", "C", 0.1]}}})
    with pytest.raises(ValueError, match="dose_axes must map an axis name"):
        parse_table("d", {"reference": "a", "dose_axes": "miss rate", "rows": {"a": {"eval": []}}})
    shutil.rmtree(run_dirs(settings, table, table.rows["gt"])[0])  # no reference line
    write_report(settings, [table], [table], doc)
    assert "![Dose-response of D](results_dose_d.png)" in doc.read_text()
    for name in ("lo", "hi", "fp"):  # their records gone: no point left, and no stale figure
        shutil.rmtree(run_dirs(settings, table, table.rows[name])[0])
    write_report(settings, [table], [table], doc)
    assert not (tmp_path / "study_val_mini" / "d" / "dose_response.png").exists()
    assert "results_dose_d.png" not in doc.read_text()

def test_a_study_started_again_runs_only_what_lacks_episodes(tmp_path):
    from torchnav.study.plan import run_dirs
    from torchnav.study.status import pending_jobs, wanted_episodes

    table = parse_table("t", {"title": "T", "reference": "h", "rows": {
        "h": {"eval": ["policy=frontier"]},
        "rl": {"train": ["experiment=policy_compressed_discrete_vit_type2"],
               "eval": ["enhance=no_dynamic_goal"]}}})
    settings = StudySettings(split="val_mini", episodes=2, out_root=str(tmp_path))
    jobs = study_jobs(settings, [table])
    assert pending_jobs(settings, [table], jobs) == jobs  # nothing on disk: everything
    first = sorted(wanted_episodes("val_mini", 2))

    def complete(run, indices=first):
        run.mkdir(parents=True)
        (run / "episodes.jsonl").write_text(
            "".join(json.dumps({"episode_index": i}) + "\n" for i in indices))

    complete(run_dirs(settings, table, table.rows["h"])[0])
    rl = [*run_dirs(settings, table, table.rows["rl"]),
          *run_dirs(settings, table, table.rows["rl"], init=True)]
    for run in rl[:-1]:
        complete(run)
    complete(rl[-1], first[:1])  # one untrained-start seed lacks an episode
    left = pending_jobs(settings, [table], jobs)
    assert [j.name for j in left] == ["train.policy_compressed_discrete_vit_type2-f2000",
                                      "init.t.rl.s2"]  # its training: the eval reads it
    with (rl[-1] / "episodes.jsonl").open("a") as f:
        f.write(json.dumps({"episode_index": first[1]}) + "\n")
    assert pending_jobs(settings, [table], jobs) == []  # no training without weights needed
    status = row_status(settings, table, table.rows["rl"])
    assert status.state == "done" and status.training.startswith("not on disk")
