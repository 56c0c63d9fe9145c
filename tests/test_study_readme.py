"""The README's study block: rows with results, findings run so far, only the block rewritten."""

import pytest

from torchnav.study.readme_block import BEGIN, END, replace_block, study_block


def _entry(row, episodes=None, **figures):
    r = {"table": "perception", "row": row, "label": row.upper(), "reference": "ref"}
    if episodes:
        r.update(episodes=episodes, **figures)
    return r


def test_block_lists_reference_rows_with_their_compared_rows_and_findings_that_ran():
    entries = [
        _entry("ref", 10, SR=0.9, SR_ci=0.05, SPL=0.5, **{"D-SR": 0.7, "D-SPL": 0.4}),
        _entry("row", 8, SR=0.75, SPL=0.4, **{"D-SR": 0.6, "D-SPL": 0.35},
               vs_ref_SR={"mean": -0.125, "ci": 0.1, "ci_house": 0.2, "p": 0.5}),
        _entry("far", 3, SR=0.5, SPL=0.3, **{"D-SR": 0.2, "D-SPL": 0.1}),
        _entry("missing"),
        {**_entry("other", 4, SR=0.5, SPL=0.2, **{"D-SR": 0.1, "D-SPL": 0.1}),
         "reference": "other"},  # a second reference, nothing compared with it
        {**_entry("waits"), "reference": "gone"},  # its reference has no results
    ]
    judged = [
        {"id": "a", "claim": "A wins", "verdict": "inconclusive", "tests": [
            {"metric": "SR", "comparison": "ref - row", "expected": 1, "verdict": "inconclusive",
             "mean": 0.125, "ci": 0.1, "ci_house": 0.2, "won": 2, "lost": 1, "p": 0.5,
             "episodes": 8, "margin": 0}]},
        {"id": "b", "claim": "B wins", "verdict": "not run", "tests": []},
    ]
    lines = study_block(entries, judged, {"perception": 1200}).splitlines()
    assert lines[2] == ("| perception | REF | 10 of 1200 | 90.0 ±5.0 | 50.0 | 70.0 | 40.0 "
                        "| 2 of 3, 3-8 episodes |")
    assert lines[3] == "| perception | OTHER | 4 of 1200 | 50.0 | 20.0 | 10.0 | 10.0 | 0 of 0 |"
    assert not any(x in "".join(lines) for x in ("ROW", "FAR", "MISSING", "WAITS"))
    assert "(1 of 2 wait for rows that have not run)" in lines[5]
    assert any(x.startswith("- **(a) A wins**: inconclusive") for x in lines)
    assert not any("(b)" in x for x in lines)


def test_only_the_block_is_rewritten_and_missing_markers_are_named():
    text = f"# t\nabove\n{BEGIN}\nold rows\n{END}\nbelow\n"
    assert replace_block(text, "new rows") == f"# t\nabove\n{BEGIN}\nnew rows\n{END}\nbelow\n"
    with pytest.raises(ValueError, match="end study"):
        replace_block(f"above\n{BEGIN}\nold\n", "new")
