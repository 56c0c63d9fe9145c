"""Median wall time of several calls timed call by call in turn (machine load hits all alike).

>>> ms = median_ms({"a": lambda: sum(range(100)), "b": lambda: sum(range(10))}, rounds=3)
>>> sorted(ms), all(v > 0 for v in ms.values())
(['a', 'b'], True)
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_ms(calls: dict[str, Callable[[], object]], rounds: int) -> dict[str, float]:
    """Return each call's median milliseconds over ``rounds`` rounds of one call each."""
    times: dict[str, list[float]] = {name: [] for name in calls}
    for _ in range(rounds):
        for name, call in calls.items():
            t0 = time.perf_counter()
            call()
            times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(t) * 1e3 for name, t in times.items()}
