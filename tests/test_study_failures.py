"""The study's failure analysis on hand-made records: outcomes (``wrong_object`` split by
the distance to the success region), the reference -> row flows, the funnel "goal seen?"
-> "reached?" -> "stopped right?", records that predate the funnel's fields, and the
files the report writes."""

import json
from pathlib import Path

import pytest

from torchnav.study.outcome_flows import (
    episode_outcome,
    funnel_paths,
    funnel_sankey,
    new_and_gone,
    outcome_flows,
    outcome_sankey,
)
from torchnav.study.report import failures_json, failures_markdown, write_failure_analysis
from torchnav.study.row_results import load_row
from torchnav.study.sankey import Sankey, sankey_html, sankey_png
from torchnav.study.tables import parse_table

# (goal_seen, reached, failure, dts) -> the funnel path worked out by hand
FUNNEL_CASES = [
    ((True, True, "success", 0.0), ("seen", "reached", "stopped inside")),
    ((True, True, "wrong_object", 0.3), ("seen", "reached", "stopped near the goal")),
    ((True, False, "wrong_object", 1.0), ("seen", "not reached", "stopped near the goal")),
    ((True, False, "wrong_object", 4.0), ("seen", "not reached",
                                          "stopped far from the goal")),
    ((False, False, "wrong_object", 1.01), ("never seen", "not reached",
                                            "stopped far from the goal")),
    ((False, False, "goal_never_seen", 6.0), ("never seen", "not reached", "did not stop")),
    ((True, True, "stuck", 2.0), ("seen", "reached", "did not stop")),
    ((True, False, "wrong_floor", 3.0), ("seen", "not reached", "did not stop")),
    ((None, False, "not_reached", 2.5), ("no map", "not reached", "did not stop")),
]


def record(i: int, goal_seen, reached, failure: str, dts: float, funnel: bool = True) -> dict:
    s = float(failure == "success")
    r = {"episode_index": i, "scene_id": f"h{i % 2}", "failure": failure, "success": s,
         "spl": 0.5 * s, "dts": dts, "d_success": s, "d_spl": 0.5 * s, "d_dts": dts}
    if funnel:
        r.update(goal_seen=goal_seen, reached=reached)
    return r


def write_records(directory: Path, records: list[dict]) -> Path:
    directory.mkdir(parents=True)
    (directory / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    return directory


def case_records(funnel: bool = True) -> list[dict]:
    return [record(i, *case, funnel=funnel) for i, (case, _) in enumerate(FUNNEL_CASES)]


def test_a_stop_outside_the_region_is_near_within_1_m_of_it_else_a_false_positive():
    outcomes = [episode_outcome(r) for r in case_records()]
    assert outcomes == ["success", "stopped_near_goal", "stopped_near_goal",
                        "stopped_far_from_goal", "stopped_far_from_goal",
                        "goal_never_seen", "stuck", "wrong_floor", "not_reached"]
    assert episode_outcome(record(0, True, False, "wrong_object", 1.5), near=2.0) == \
        "stopped_near_goal"


def test_funnel_paths_and_flows_sum_to_the_episodes():
    paths = funnel_paths(case_records())
    expected = {}
    for _, path in FUNNEL_CASES:
        expected[path] = expected.get(path, 0) + 1
    assert paths == expected
    assert sum(paths.values()) == len(FUNNEL_CASES)
    s = funnel_sankey(paths, "row")
    assert s.node_totals(0) == {"seen": 6, "never seen": 2, "no map": 1}
    assert s.node_totals(2) == {"stopped inside": 1, "stopped near the goal": 2,
                                "stopped far from the goal": 2, "did not stop": 4}
    for gap in (0, 1):  # both link columns carry every episode
        assert sum(n for k, n in s.links.items() if k[0] == gap) == len(FUNNEL_CASES)
    assert s.links[0, "seen", "not reached"] == 3 and s.links[1, "reached", "did not stop"] == 1
    assert s.node_totals(1) == {"reached": 3, "not reached": 6}


def test_records_without_goal_seen_or_reached_have_no_funnel(tmp_path):
    assert funnel_paths(case_records(funnel=False)) is None
    mixed = case_records()
    del mixed[3]["reached"]
    assert funnel_paths(mixed) is None
    assert funnel_paths([record(0, None, False, "not_reached", 1.0)]) == {
        ("no map", "not reached", "did not stop"): 1}  # None: no map, not missing


def test_reference_to_row_flows_sum_to_the_shared_episodes(tmp_path):
    ref = load_row([write_records(tmp_path / "r", case_records())], range(9))
    other_recs = [record(i, True, True, "success", 0.0) for i in range(5)]
    other_recs[0] = record(0, True, True, "wrong_object", 2.0)
    other = load_row([write_records(tmp_path / "o", other_recs)], range(9))
    flows = outcome_flows(ref.runs[0], other.runs[0])
    assert sum(flows.values()) == 5  # the episodes both rows hold
    assert flows == {("success", "stopped_far_from_goal"): 1,
                     ("stopped_near_goal", "success"): 2,
                     ("stopped_far_from_goal", "success"): 2}
    assert new_and_gone(flows, "stopped_far_from_goal") == (1, 2)
    s = outcome_sankey(flows, ("r", "o"))
    assert s.node_totals(0) == {"success": 1, "stopped_near_goal": 2,
                                "stopped_far_from_goal": 2}
    assert sankey_png(s, tmp_path / "s.png").stat().st_size > 1000
    assert "sankey" in sankey_html(s, tmp_path / "s.html").read_text().lower()


def test_report_writes_breakdown_funnel_and_notes_rows_that_predate_it(tmp_path):
    table = parse_table("t", {"title": "T", "reference": "new", "rows": {
        "new": {"eval": []}, "old": {"eval": [], "label": "Old run"}}})
    old = case_records(funnel=False)  # vs new: episodes 0, 1 stop far, 3 succeeds
    old[0] = record(0, None, None, "wrong_object", 3.0, funnel=False)
    old[1] = record(1, None, None, "wrong_object", 2.0, funnel=False)
    old[3] = record(3, None, None, "success", 0.0, funnel=False)
    rows = {"new": load_row([write_records(tmp_path / "n0", case_records()),
                             write_records(tmp_path / "n1", case_records())], range(9)),
            "old": load_row([write_records(tmp_path / "o", old)], range(9))}
    md = failures_markdown(table, rows)
    breakdown = next(x for x in md.splitlines() if x.startswith("| new |"))
    assert "| 2 (11 %) | 4 (22 %) | 4 (22 %) |" in breakdown  # both seeds counted
    assert breakdown.endswith("| - |")  # the reference row
    assert next(x for x in md.splitlines() if x.startswith("| Old run | 1 (11 %)")).endswith(
        "| +2 / -1 of 9 |")
    assert "stopped_far_from_goal" in md and "wrong_object" not in md
    funnel = [x for x in md.splitlines() if x.startswith("| new | 18 |")]
    assert funnel == ["| new | 18 | 12 (67 %) | 4 (22 %) | 2 (11 %) | 6 (33 %) | 12 (67 %) "
                      "| 2 (11 %) | 4 (22 %) | 4 (22 %) | 8 (44 %) |"]
    assert "| Old run | 9 | n/a: its records predate `goal_seen` / `reached`" in md
    data = failures_json(table, rows)
    assert data["near_goal_distance_m"] == 1.0
    assert sum(p["episodes"] for p in data["rows"]["new"]["funnel"]) == 18
    assert data["rows"]["old"]["funnel"] is None and "funnel_note" in data["rows"]["old"]
    assert data["rows"]["new"]["outcomes"] == {  # both seeds
        "success": 2, "stopped_near_goal": 4, "stopped_far_from_goal": 4,
        "wrong_floor": 2, "stuck": 2, "goal_never_seen": 2, "not_reached": 2}
    assert data["rows"]["old"]["outcomes"]["stopped_far_from_goal"] == 3  # from dts
    assert data["rows"]["old"]["far_vs_reference"] == {"new": 2, "gone": 1, "episodes": 9}

    write_failure_analysis(table, rows, tmp_path)
    for name in ("failures.md", "failures.json", "sankey_old.html", "sankey_old.png",
                 "funnel_new.html", "funnel_new.png"):
        assert (tmp_path / name).exists(), name
    assert not (tmp_path / "funnel_old.html").exists()  # not guessed
    assert not (tmp_path / "sankey_new.html").exists()  # the reference row itself


def test_bad_failure_threshold_or_link_is_named():
    with pytest.raises(ValueError, match="failure='lost'.*allowed"):
        episode_outcome(record(0, True, True, "lost", 0.0))
    with pytest.raises(ValueError, match="near: must be"):
        episode_outcome(record(0, True, True, "wrong_object", 0.5), near=-1.0)
    with pytest.raises(ValueError, match="goal_seen='yes'.*allowed"):
        funnel_paths([record(0, "yes", True, "success", 0.0)])
    with pytest.raises(ValueError, match="links: .*'seen'"):
        Sankey((("a",), ("b",)), {(0, "seen", "b"): 1}, ("x", "y"), "t")
