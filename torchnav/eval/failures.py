"""What a finished episode looked like: the failure analysis of the evaluation records.

Modes, checked in this order: ``success``; ``wrong_object`` (stop called outside the
success region: a false detection or stopping too far); ``wrong_floor`` (ended on
another storey); ``stuck`` (moved less than ``stuck_distance`` metres over the last
``stuck_steps`` steps of an episode that ran out of time); ``goal_never_seen`` (the goal
category never reached the map); ``seen_not_reached``. Without a map (``goal_seen``
None) the last two merge into ``not_reached``.

>>> import torch
>>> failure_mode(False, False, False, True, torch.zeros(200))
'stuck'
>>> failure_mode(False, True, False, True, torch.arange(10.0))
'wrong_object'
"""

from __future__ import annotations

import torch

FAILURE_MODES = ("success", "wrong_object", "wrong_floor", "stuck", "goal_never_seen",
                 "seen_not_reached", "not_reached")


def failure_mode(success: bool, stopped: bool, wrong_floor: bool, goal_seen: bool | None,
                 path_length: torch.Tensor, stuck_steps: int = 100,
                 stuck_distance: float = 0.5) -> str:
    """Return the episode's mode, one of :data:`FAILURE_MODES`.

    Args:
        success: the episode succeeded.
        stopped: the agent called stop.
        wrong_floor: the episode ended on another storey than the goal's.
        goal_seen: the goal category reached the map; None without a map.
        path_length: (T+1,) cumulative path length after each step, metres.
        stuck_steps: steps at the end over which a stuck episode barely moves.
        stuck_distance: metres moved over those steps below which it is stuck.
    """
    if success:
        return "success"
    if stopped:
        return "wrong_object"
    if wrong_floor:
        return "wrong_floor"
    if path_length.shape[0] > stuck_steps and float(
            path_length[-1] - path_length[-1 - stuck_steps]) < stuck_distance:
        return "stuck"
    if goal_seen is None:
        return "not_reached"
    return "seen_not_reached" if goal_seen else "goal_never_seen"
