"""Human expert baseline: people teleoperate the agent's robot in a browser.

They play the agents' episodes under the agents' conditions (egocentric RGB-D at the
configured resolution, goal category, step count, the same four actions and step
limit) and are scored by the agents' metric code. Pieces, one per module:
``selection`` (the val subset that keeps a reference policy's SR), ``protocol`` (the
study's fixed conditions), ``participants`` (atomic per-participant records),
``game`` (one teleoperated episode), ``app`` (which episode next, steps, refusals),
``server`` and ``page`` (HTTP and the browser page), ``scoring`` (tables).
Run it with ``recipes/human_baseline.py``.
"""
