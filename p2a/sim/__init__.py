"""Simulated Franka Panda drawing on a whiteboard, and the takeover scenarios.

Layout (only :mod:`p2a.sim.pybullet_adapter` imports pybullet):

* :class:`PyBullet` — the adapter that owns every physics call.
* :class:`Panda` — the robot with its pen; :class:`RobotModel` one state + model snapshot.
* :class:`TaskSpaceImpedance` — the paper's controller (torch float64).
* :class:`Whiteboard`, :class:`Ink` — the task: board frame, workspace, ink.
* :class:`PathReference` — smooth desired paths through 20 Hz knots.
* :mod:`p2a.sim.teleop` — :class:`Channel`, :class:`Watchdog`, :class:`TeleOperator`,
  :class:`HandDrag`, :class:`ReleaseDetector`.
* :class:`World` — all of it stepped at 1 kHz; :mod:`p2a.sim.scenarios` — ``run_passive``,
  ``run_active``; :mod:`p2a.sim.render` — board PNG and GIF.

Example:
    >>> from p2a.sim import World
    >>> with World() as w:
    ...     w.place([0.0, 0.0])
    ...     bool(w.board.touching(w.robot.pen_pose()[0]))
    True
"""

from .controller import ControlTerms, TaskSpaceImpedance, orientation_error
from .panda import PANDA_TORQUE_LIMITS, Panda, RobotModel
from .pybullet_adapter import PyBullet
from .reference import PathReference
from .scenarios import TakeoverResult, run_active, run_passive
from .teleop import Channel, HandDrag, ReleaseDetector, TeleOperator, Watchdog
from .whiteboard import Ink, Whiteboard, distance_to_polyline
from .world import World, WorldConfig

__all__ = ["PyBullet", "Panda", "RobotModel", "PANDA_TORQUE_LIMITS", "TaskSpaceImpedance",
           "orientation_error", "ControlTerms", "Whiteboard", "Ink", "distance_to_polyline",
           "PathReference", "Channel", "Watchdog", "TeleOperator", "HandDrag",
           "ReleaseDetector", "World", "WorldConfig", "run_passive", "run_active",
           "TakeoverResult"]
