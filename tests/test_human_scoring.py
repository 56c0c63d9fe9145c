"""The participants' table: completeness per participant, the mean over finishers only,
no interval from one value; damaged records and protocols give named errors."""

import importlib.util
import json
from pathlib import Path

import pytest

from torchnav.human.participants import ParticipantStore
from torchnav.human.protocol import Protocol
from torchnav.human.scoring import participant_table, write_tables

_RECIPE = Path(__file__).resolve().parents[1] / "recipes" / "human_baseline.py"
_spec = importlib.util.spec_from_file_location("human_baseline_recipe", _RECIPE)
human_baseline = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(human_baseline)

EPISODES = (3, 7, 9)


def record(index, success, final):
    """A straight 2 m episode ending ``final`` m from the success region."""
    return {"episode_index": index, "episode_id": f"val-{index}", "scene_id": "s",
            "category": "tv", "geodesic_distance": 2.0, "success": success, "stopped": True,
            "distance": [2.0, 1.0, final], "path_length": [0.0, 1.0, 2.0]}


@pytest.fixture()
def root(tmp_path):
    Protocol(split="val_mini", episodes=EPISODES, practice_min=0).save_or_check(tmp_path)
    played = {"ann": [True, True, False], "bob": [True, False, True], "cy": [True],
              "dee": [False, True]}
    for pid, outcomes in played.items():
        store = ParticipantStore(tmp_path, "evaluation", pid)
        for index, ok in zip(EPISODES, outcomes, strict=False):
            store.write_record(f"e{index}", record(index, ok, 0.0 if ok else 1.5))
    return tmp_path


def test_completeness_and_the_mean_over_finishers(root):
    table, rows = participant_table(root)
    lines = table.splitlines()
    by_name = {line.split(" | ")[0].strip("| "): line for line in lines[2:6]}
    assert by_name["ann"].startswith("| ann | 3 of 3 | 0.667 ± ")
    assert by_name["cy"].startswith("| cy | 1 of 3 (n = 1) | 1.000 | ")  # no "± 0.000"
    assert "± 0.000" not in by_name["cy"]
    assert by_name["dee"].startswith("| dee | 2 of 3 | 0.500 ± ")
    mean = lines[6]
    # SR of ann and bob only (2/3 each): cy and dee have not finished
    assert mean.startswith("| mean over participants who played all 3 (2) | 6 | 0.667 ± 0.000")
    assert lines[-1] == "Not in the mean (not finished): cy (1 of 3), dee (2 of 3)."
    assert [r.get("played") for r in rows] == [3, 3, 1, 2, None]


def test_one_finisher_has_no_interval_and_none_gives_no_mean(root):
    ParticipantStore(root, "evaluation", "bob").dir.joinpath("e9.json").unlink()
    table, _ = participant_table(root)
    mean = next(line for line in table.splitlines() if line.startswith("| mean"))
    assert mean.startswith("| mean over participants who played all 3 (1) | 3 (n = 1 "
                           "participant) | 0.667 | ")
    ParticipantStore(root, "evaluation", "ann").dir.joinpath("e3.json").unlink()
    table, rows = participant_table(root)
    assert "| mean" not in table
    assert table.endswith("No mean: no participant has played all 3 episodes yet.")


def test_score_names_a_damaged_record(root, capsys):
    bad = ParticipantStore(root, "evaluation", "bob").dir / "e7.json"
    bad.write_text('{"episode_index": 7, "dist')  # torn by hand
    with pytest.raises(SystemExit) as e:
        human_baseline.main(["score", "--results", str(root)])
    err = capsys.readouterr().err
    assert e.value.code == 2 and str(bad) in err and "damaged trajectory record" in err
    bad.write_text(json.dumps({"episode_index": 7}))  # JSON, but not a trajectory
    with pytest.raises(SystemExit):
        human_baseline.main(["score", "--results", str(root)])
    assert "field 'distance'" in capsys.readouterr().err
    bad.write_text("[1, 2]")
    with pytest.raises(ValueError, match="a JSON list, not an object"):
        write_tables(root)


def test_score_names_a_missing_or_damaged_protocol(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        human_baseline.main(["score", "--results", str(tmp_path)])
    assert e.value.code == 2 and "no protocol here" in capsys.readouterr().err
    (tmp_path / "protocol.json").write_text("{")
    with pytest.raises(SystemExit):
        human_baseline.main(["score", "--results", str(tmp_path)])
    assert "damaged protocol" in capsys.readouterr().err


def test_score_prints_and_writes_the_tables(root, capsys):
    human_baseline.main(["score", "--results", str(root)])
    out = capsys.readouterr().out
    assert "| ann | 3 of 3 |" in out and (root / "evaluation_summary.md").exists()
    rows = json.loads((root / "evaluation_summary.json").read_text())
    assert rows[0]["name"] == "ann" and rows[0]["played"] == 3 and rows[0]["total"] == 3


def test_an_old_protocol_without_practice_min_asks_for_no_practice(tmp_path):
    data = Protocol(split="val_mini", episodes=EPISODES).to_json()
    del data["practice_min"]
    (tmp_path / "protocol.json").write_text(json.dumps(data))
    assert Protocol.load(tmp_path).practice_min == 0
    data["colour"] = "red"
    (tmp_path / "protocol.json").write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"unknown fields \['colour'\]"):
        Protocol.load(tmp_path)
