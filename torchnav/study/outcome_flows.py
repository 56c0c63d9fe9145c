"""Failure analysis of a table's rows, from their episode records: each episode's outcome,
the outcome counts, how episodes flow from the reference row's outcome to another row's,
and the funnel "goal seen?" -> "reached?" -> "stopped right?".

**Outcomes** are the ``failure`` field of the records (:mod:`torchnav.eval.failures`) with
``wrong_object`` (stop called outside the success region) split by ``dts``, the
geodesic distance (around walls) from the stop to the success region of the episode's
storey, which every record holds:

* ``stopped_near_goal``: ``dts <= near`` (:data:`NEAR_GOAL_DISTANCE`, 1.0 m), a stop
  within ``1 + near`` m of a goal instance (success distance 1.0 m): stopping short of a
  real instance or one mapped a little off, or a false detection beside one.
* ``stopped_far_from_goal``: ``dts > near``. The local planner stops within 0.75 m of a
  mapped goal cell (``stop_distance`` 0.25 m from goal cells dilated by 0.5 m), so the
  map held the goal category where no instance of the episode's storey is reachable
  within ``0.25 + near`` m: a false detection (the issue's "stopped at a false
  positive"), or, as ground-truth detections show, a real goal the stop is not
  near by the geodesic: most likely behind a wall (the dilation crosses it, the
  geodesic runs round) or on another storey (docs/study.md). One row's records cannot
  tell these apart; its far stops beyond those of the ground-truth row (the perception
  table's reference) are the detections' doing: :func:`new_and_gone` of the flows.

**Funnel** stages: the goal category reached the map (``goal_seen``: "seen",
"never seen", "no map" for a chain without one), the agent stood in the success region
at some step (``reached``), and how it ended (:data:`ENDS`: a stop inside the region is
the success, a stop outside is split as above, "did not stop" ran out of time). A row
whose records predate ``goal_seen`` / ``reached`` has no funnel (:func:`funnel_paths`
returns None): its flows are not guessed.

>>> a = [{"episode_index": 0, "failure": "success", "dts": 0.0},
...      {"episode_index": 1, "failure": "wrong_object", "dts": 3.2}]
>>> b = [{"episode_index": 0, "failure": "wrong_object", "dts": 0.4},
...      {"episode_index": 1, "failure": "stuck", "dts": 5.0}]
>>> outcome_flows(a, b)
{('success', 'stopped_near_goal'): 1, ('stopped_far_from_goal', 'stuck'): 1}
>>> new_and_gone(outcome_flows(a, b), "stopped_far_from_goal")
(0, 1)
>>> funnel_paths([{**a[0], "goal_seen": True, "reached": True}])
{('seen', 'reached', 'stopped inside'): 1}
"""

from __future__ import annotations

import math
from collections import Counter

from torchnav.eval.failures import FAILURE_MODES
from torchnav.study.sankey import Sankey

NEAR_GOAL_DISTANCE = 1.0  # m beyond the success region within which a stop is "near"
OUTCOMES = ("success", "stopped_near_goal", "stopped_far_from_goal",
            *(m for m in FAILURE_MODES if m not in ("success", "wrong_object")))
SEEN = ("seen", "never seen", "no map")
REACHED = ("reached", "not reached")
ENDS = ("stopped inside", "stopped near the goal", "stopped far from the goal",
        "did not stop")
FUNNEL_STAGES = (SEEN, REACHED, ENDS)
FUNNEL_TITLES = ("goal seen?", "reached?", "stopped right?")
_END_OF = {"success": ENDS[0], "stopped_near_goal": ENDS[1],
           "stopped_far_from_goal": ENDS[2]}


def _check_near(near: float) -> float:
    near = float(near)
    if not (math.isfinite(near) and near >= 0):
        raise ValueError(f"near: must be a finite number of metres >= 0, got {near!r}")
    return near


def episode_outcome(record: dict, near: float = NEAR_GOAL_DISTANCE) -> str:
    """Return the record's outcome, one of :data:`OUTCOMES`."""
    failure = record["failure"]
    if failure not in FAILURE_MODES:
        raise ValueError(f"failure={failure!r} (episode {record.get('episode_index')}) is "
                         f"unknown; allowed: {list(FAILURE_MODES)}")
    if failure != "wrong_object":
        return failure
    return ("stopped_near_goal" if float(record["dts"]) <= _check_near(near)
            else "stopped_far_from_goal")


def outcome_counts(records: list[dict], near: float = NEAR_GOAL_DISTANCE) -> dict[str, int]:
    """Return {outcome: episodes} over ``records``, in :data:`OUTCOMES` order."""
    counts = Counter(episode_outcome(r, near) for r in records)
    return {m: counts[m] for m in OUTCOMES if counts.get(m)}


def outcome_flows(ref: list[dict], other: list[dict],
                  near: float = NEAR_GOAL_DISTANCE) -> dict[tuple[str, str], int]:
    """Return {(reference outcome, other outcome): episodes} over their shared episodes."""
    a = {r["episode_index"]: episode_outcome(r, near) for r in ref}
    b = {r["episode_index"]: episode_outcome(r, near) for r in other}
    return dict(Counter((a[i], b[i]) for i in sorted(set(a) & set(b))))


def new_and_gone(flows: dict[tuple[str, str], int], outcome: str) -> tuple[int, int]:
    """Return the episodes of :func:`outcome_flows` that end in ``outcome`` in the other
    row but not in the reference, and those that do in the reference but not the other."""
    new = sum(n for (a, b), n in flows.items() if b == outcome != a)
    gone = sum(n for (a, b), n in flows.items() if a == outcome != b)
    return new, gone


def outcome_sankey(flows: dict[tuple[str, str], int], names: tuple[str, str]) -> Sankey:
    """Return the Sankey of :func:`outcome_flows` between rows ``names`` (ref, other)."""
    return Sankey((OUTCOMES, OUTCOMES), {(0, a, b): n for (a, b), n in flows.items()},
                  (f"{names[0]}:", f"{names[1]}:"),
                  f"episode outcomes: {names[0]} -> {names[1]}")


def funnel_available(records: list[dict]) -> bool:
    """Return whether every record holds ``goal_seen`` and ``reached`` (records written
    before they were recorded lack them)."""
    return all("goal_seen" in r and "reached" in r for r in records)


def funnel_path(record: dict, near: float = NEAR_GOAL_DISTANCE) -> tuple[str, str, str]:
    """Return the record's (seen, reached, end) nodes of the funnel."""
    seen = record["goal_seen"]
    if seen not in (True, False, None):
        raise ValueError(f"goal_seen={seen!r} (episode {record.get('episode_index')}); "
                         "allowed: true, false, null (no map)")
    return ({True: SEEN[0], False: SEEN[1], None: SEEN[2]}[seen],
            REACHED[0] if record["reached"] else REACHED[1],
            _END_OF.get(episode_outcome(record, near), ENDS[3]))


def funnel_paths(records: list[dict], near: float = NEAR_GOAL_DISTANCE
                 ) -> dict[tuple[str, str, str], int] | None:
    """Return {(seen, reached, end): episodes} over ``records``, or None when some record
    lacks ``goal_seen`` or ``reached`` (:func:`funnel_available`)."""
    if not funnel_available(records):
        return None
    paths = Counter(funnel_path(r, near) for r in records)
    order = {p: i for i, p in enumerate((s, r, e) for s in SEEN for r in REACHED for e in ENDS)}
    return dict(sorted(paths.items(), key=lambda kv: order[kv[0]]))


def funnel_sankey(paths: dict[tuple[str, str, str], int], name: str) -> Sankey:
    """Return the funnel's Sankey (seen -> reached -> end) of a row's :func:`funnel_paths`."""
    links = Counter()
    for (s, r, e), n in paths.items():
        links[0, s, r] += n
        links[1, r, e] += n
    return Sankey(FUNNEL_STAGES, dict(links), FUNNEL_TITLES,
                  f"{name}: goal seen? -> reached? -> stopped right?")
