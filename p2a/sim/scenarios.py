"""The two takeover scenarios of the paper (§IV-B, §IV-C) on the simulated Panda.

* :func:`run_passive` (:mod:`p2a.sim.passive`) — teleoperation lost: the watchdog notices,
  GeoGP predicts the rest from the measured path, the arm completes what it can.
* :func:`run_active` (:mod:`p2a.sim.active`) — drag and release: the release is detected, the
  skill classified from a library and completed.

Both check every setting first (:mod:`p2a.sim.settings`, :func:`p2a.sim.setup.prepare`) and
return a :class:`TakeoverResult` whose ``metrics["outcome"]`` is ``completed``, ``held`` or
``aborted`` with a one-line ``reason`` (:mod:`p2a.sim.outcome`).
"""

from __future__ import annotations

from .active import run_active
from .passive import run_passive
from .report import TakeoverResult
from .settings import ACTIVE, PASSIVE
from .setup import similarity

__all__ = ["TakeoverResult", "run_passive", "run_active", "similarity", "PASSIVE", "ACTIVE"]
