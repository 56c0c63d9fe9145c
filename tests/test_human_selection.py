"""Evaluation-subset selection on synthetic reference successes."""

import numpy as np
import pytest

from torchnav.human.protocol import Protocol, play_order
from torchnav.human.selection import load_reference, select_subset, subset_success_rate


@pytest.mark.parametrize("rate", [0.0, 0.07, 0.31, 0.5, 0.666, 0.93, 1.0])
@pytest.mark.parametrize("size", [25, 50, 100, 333])
def test_subset_keeps_success_rate(rate, size):
    rng = np.random.default_rng(int(rate * 1000) + size)
    success = {i: bool(s) for i, s in enumerate(rng.random(1000) < rate)}
    split_sr = sum(success.values()) / len(success)
    subset = select_subset(success, size)
    assert len(subset) == len(set(subset)) == size
    assert subset == sorted(subset) and set(subset) <= set(success)
    assert abs(subset_success_rate(success, subset) - split_sr) <= 0.02
    assert subset == select_subset(success, size)  # deterministic
    assert select_subset(success, size, seed=1) != subset or split_sr in (0.0, 1.0)


def test_tolerance_boundary_is_inclusive():
    success = {i: i < 31 for i in range(50)}  # SR 0.62; 25 episodes give 16/25 = 0.64
    assert subset_success_rate(success, select_subset(success, 25)) == 0.64


def test_subset_spreads_over_groups():
    # 5 houses x 200 episodes like Gibson val; house 4 is much harder
    success = {i: (i % 7 != 0) if i < 800 else (i % 3 == 0) for i in range(1000)}
    groups = {i: f"house{i // 200}" for i in range(1000)}
    subset = select_subset(success, 50, groups=groups)
    counts = np.bincount([i // 200 for i in subset], minlength=5)
    assert counts.min() >= 8 and counts.max() <= 12, counts
    assert abs(subset_success_rate(success, subset) - np.mean(list(success.values()))) <= 0.02


def test_subset_refusals():
    success = {i: i < 3 for i in range(10)}  # SR 0.3: 5 episodes give 0.2 or 0.4
    with pytest.raises(ValueError, match=r"sizes that fit nearby: \[7, 10\]"):
        select_subset(success, 5)
    # the hint names smaller sizes too where they fit (9 does not, 7 does: 2/7 = 0.286)
    with pytest.raises(ValueError, match=r"sizes that fit nearby: \[7, 10\]"):
        select_subset(success, 9)
    assert len(select_subset(success, 7)) == 7
    with pytest.raises(ValueError, match="size"):
        select_subset(success, 11)
    with pytest.raises(ValueError, match="size"):
        select_subset(success, 0)
    with pytest.raises(ValueError, match="groups"):
        select_subset(success, 10, groups={0: "a"})


def test_reference_from_evaluate_jsonl(tmp_path):
    path = tmp_path / "episodes.jsonl"
    lines = [f'{{"episode_index": {i}, "success": {float(i % 2)}, "scene_id": "s{i % 3}"}}'
             for i in range(40)]
    path.write_text("\n".join(lines) + "\n")
    success, scenes = load_reference(path)
    assert len(success) == 40 and sum(success.values()) == 20 and scenes[4] == "s1"
    assert subset_success_rate(success, select_subset(success, 30, groups=scenes)) == 0.5


def test_protocol_order_and_storage(tmp_path):
    order = play_order(list(range(10)), seed=3)
    assert sorted(order) == list(range(10)) and order != tuple(range(10))
    p = Protocol(split="val_mini", episodes=order)
    p.save_or_check(tmp_path)
    Protocol(split="val_mini", episodes=order).save_or_check(tmp_path)  # same: accepted
    with pytest.raises(ValueError, match="max_steps"):
        Protocol(split="val_mini", episodes=order, max_steps=100).save_or_check(tmp_path)
    with pytest.raises(ValueError, match="repeats"):
        Protocol(split="val_mini", episodes=(1, 1))
