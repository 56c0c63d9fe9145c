"""Success rate by start distance, on hand-made records."""

import pytest

from torchnav.eval.distance_bins import success_by_distance


def test_bins_split_at_their_edges_with_hand_computed_rates():
    rows = [{"geodesic_distance": d, "success": s} for d, s in [
        (1.5, 1), (4.99, 1), (5.0, 0), (9.0, 1), (9.5, 1), (10.0, 0), (30.0, 0), (15.0, 1)]]
    bins = success_by_distance(rows)
    assert [b.label for b in bins] == ["0-5 m", "5-10 m", "10-15 m", "15+ m"]
    assert [b.episodes for b in bins] == [2, 3, 1, 2]
    assert [b.sr for b in bins] == [1.0, pytest.approx(2 / 3), 0.0, 0.5]
    # 1.96 * sqrt(p (1 - p) / (n - 1)): 0 for an all-success bin, None for a single episode
    assert bins[0].ci == 0.0 and bins[2].ci is None
    assert bins[1].ci == pytest.approx(1.96 * (2 / 9 / 2) ** 0.5)
    assert sum(b.episodes for b in success_by_distance(rows, edges=(2.0,))) == len(rows)


def test_bad_edges_are_named():
    with pytest.raises(ValueError, match="edges"):
        success_by_distance([], edges=(10.0, 5.0))
    with pytest.raises(ValueError, match="edges"):
        success_by_distance([], edges=())
