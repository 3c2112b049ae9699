"""The takeover scenarios on the simulated Panda: the paper's two (§IV-B, §IV-C) and a 3-D one.

* :func:`run_passive` (:mod:`p2a.sim.scenarios.passive`) — teleoperation lost: the watchdog notices,
  GeoGP predicts the rest from the measured path, the arm completes what it can.
* :func:`run_active` (:mod:`p2a.sim.scenarios.active`) — drag and release: the release is detected, the
  skill classified from a library and completed.
* :func:`run_spatial` (:mod:`p2a.sim.scenarios.spatial`) — a 3-D skill in the air above the board,
  learned by guiding the arm; teleoperation of a moved, tilted copy lost, completed in 3-D.

All check every setting first (:mod:`p2a.sim.takeover.settings`, :func:`p2a.sim.takeover.setup.prepare`) and
return a :class:`TakeoverResult` whose ``metrics["outcome"]`` is ``completed``, ``held`` or
``aborted`` with a one-line ``reason`` (:mod:`p2a.sim.takeover.outcome`).
"""

from __future__ import annotations

from p2a.sim.scenarios.active import run_active
from p2a.sim.scenarios.passive import run_passive
from p2a.sim.scenarios.spatial import run_spatial
from p2a.sim.takeover.report import TakeoverResult
from p2a.sim.takeover.settings import ACTIVE, PASSIVE, SPATIAL
from p2a.sim.takeover.setup import similarity

__all__ = ["TakeoverResult", "run_passive", "run_active", "run_spatial", "similarity", "PASSIVE",
           "ACTIVE", "SPATIAL"]
