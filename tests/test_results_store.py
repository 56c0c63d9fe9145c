"""ResultsStore never drops good records: a damaged line is skipped and named, only a
torn last line is cut."""

import json

import pytest

from torchnav.eval.results_store import ResultsStore


def test_a_damaged_line_is_skipped_and_named_and_the_records_after_it_stay(tmp_path):
    lines = [json.dumps({"episode_index": i, "success": 1.0}) for i in range(5)]
    text = "\n".join([lines[0], lines[1][:15], "", '{"not": "a record"}', lines[2], lines[3],
                      lines[4]]) + "\n" + lines[4][:10]  # ... and a torn last line
    (tmp_path / "episodes.jsonl").write_text(text)
    with pytest.warns(UserWarning, match=r"lines \[2, 3, 4\] are not episode records"):
        store = ResultsStore(tmp_path, {"run": 1})
    assert store.done == {0, 2, 3, 4}
    kept = (tmp_path / "episodes.jsonl").read_text()
    assert kept == text[: text.rindex("\n") + 1]  # every line but the torn last one
    store.append({"episode_index": 1, "success": 0.0})
    with pytest.warns(UserWarning, match="not episode records"):
        assert ResultsStore(tmp_path, {"run": 1}).done == {0, 1, 2, 3, 4}


def test_results_of_another_benchmark_version_are_refused(tmp_path):
    """A folder written before the benchmark was versioned (version 1 houses) or by
    another version is refused by name, and its records stay untouched."""
    old = ResultsStore(tmp_path, {"policy": "frontier"})
    old.append({"episode_index": 0, "success": 1.0})
    before = (tmp_path / "episodes.jsonl").read_text()
    with pytest.raises(ValueError, match="benchmark version 1; this torchnav runs benchmark "
                                         "version 2"):
        ResultsStore(tmp_path, {"policy": "frontier", "benchmark_version": 2})
    assert (tmp_path / "episodes.jsonl").read_text() == before
    ResultsStore(tmp_path / "v2", {"policy": "frontier", "benchmark_version": 2})
    with pytest.raises(ValueError, match="benchmark version 2; this torchnav runs benchmark "
                                         "version 3"):
        ResultsStore(tmp_path / "v2", {"policy": "frontier", "benchmark_version": 3})


def test_a_run_directory_being_written_by_another_process_is_refused(tmp_path):
    import subprocess
    import sys

    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom torchnav.eval.results_store import "
         f"ResultsStore\nResultsStore({str(tmp_path)!r}, {{'run': 1}})\nprint('held', "
         "flush=True)\ntime.sleep(60)"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(ValueError, match="out_dir: .* being written by another running"):
            ResultsStore(tmp_path, {"run": 1})
    finally:
        holder.kill()
        holder.wait()
    ResultsStore(tmp_path, {"run": 1}).append({"episode_index": 0})  # free once it ended
    assert (tmp_path / "episodes.jsonl").read_text().count("\n") == 1
