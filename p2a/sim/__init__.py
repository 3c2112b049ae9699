"""Simulated Franka Panda drawing on a whiteboard, and the takeover scenarios.

Layout (only :mod:`p2a.sim.physics.pybullet_adapter` imports pybullet):

* :class:`PyBullet` — the adapter that owns every physics call.
* :class:`Panda` — the robot with its pen; :class:`RobotModel` one state + model snapshot.
* :class:`TaskSpaceImpedance` — the paper's controller (torch float64).
* :class:`Whiteboard`, :class:`Ink` — the task: board frame, workspace, ink.
* :class:`PathReference` — smooth desired paths through 20 Hz knots.
* :mod:`p2a.sim.network.link` — :class:`Channel`, :class:`Watchdog` (armed from the start, adaptive,
  recoverable) and :func:`simulate_link` (the link without physics);
  :mod:`p2a.sim.network.teleop` — :class:`TeleOperator`, :class:`HandDrag`, :class:`ReleaseDetector`;
  :mod:`p2a.sim.network.remote` — the teleoperated part of the passive and spatial takeovers.
* :class:`World` — all of it stepped at 1 kHz, with the torque-saturation reflex.
* :mod:`p2a.sim.takeover.reach` — :func:`check_path`: board, IK residuals and joint limits before
  motion; :mod:`p2a.sim.takeover.gate` — the prediction's calibrated tube slows and stops the arm;
  :mod:`p2a.sim.takeover.continuation` — the autonomous path after a takeover.
* :mod:`p2a.sim.takeover.settings` / :mod:`p2a.sim.takeover.setup` — how a setting is written
  and checked, the blocks every scenario shares, the world, goals and model checked once;
  :mod:`p2a.sim.takeover.outcome` — goals, ink coverage, the verdict completed / held / aborted.
* :class:`Scenario` (:mod:`p2a.sim.scenarios.base`) — a takeover scenario: schema, place, run,
  picture; :mod:`p2a.sim.scenarios.registry` — the registered ones by name (``passive``,
  ``active``, ``spatial``, and any module added to :mod:`p2a.sim.scenarios`);
  :mod:`p2a.sim.physics.render` — board PNG and GIF.

Example:
    >>> from p2a.sim import World
    >>> with World() as w:
    ...     w.place([0.0, 0.0])
    ...     bool(w.board.touching(w.robot.pen_pose()[0]))
    True

The names below are imported on first use (PEP 562): ``p2a.sim.takeover.settings`` and the
apps' setting checks do not load torch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from p2a._lazy import lazy_exports

#: submodule -> the public names it defines
_SUBMODULES = {
    "p2a.sim.physics.controller": ("ControlTerms", "TaskSpaceImpedance", "orientation_error"),
    "p2a.sim.network.link": ("Channel", "Watchdog", "simulate_link"),
    "p2a.sim.takeover.outcome": ("Goals",),
    "p2a.sim.physics.panda": ("PANDA_TORQUE_LIMITS", "Panda", "RobotModel"),
    "p2a.sim.physics.pybullet_adapter": ("PyBullet",),
    "p2a.sim.takeover.reach": ("Reach", "check_path"),
    "p2a.sim.physics.reference": ("PathReference",),
    "p2a.sim.scenarios.base": ("Scenario", "register"),
    "p2a.sim.scenarios.registry": ("TakeoverResult", "run_active", "run_passive", "run_spatial"),
    "p2a.sim.takeover.settings": ("SettingError",),
    "p2a.sim.network.teleop": ("HandDrag", "ReleaseDetector", "TeleOperator"),
    "p2a.sim.physics.whiteboard": ("Ink", "Whiteboard", "distance_to_polyline"),
    "p2a.sim.physics.world": ("World",),
    "p2a.sim.physics.world_config": ("WorldConfig",),
}
_EXPORTS = {name: module for module, names in _SUBMODULES.items() for name in names}

__all__ = ["PyBullet", "Panda", "RobotModel", "PANDA_TORQUE_LIMITS", "TaskSpaceImpedance",
           "orientation_error", "ControlTerms", "Whiteboard", "Ink", "distance_to_polyline",
           "PathReference", "Channel", "Watchdog", "simulate_link", "TeleOperator", "HandDrag",
           "ReleaseDetector", "World", "WorldConfig", "run_passive", "run_active",
           "run_spatial", "Scenario", "register", "TakeoverResult", "Goals", "SettingError",
           "Reach", "check_path"]

if TYPE_CHECKING:
    from p2a.sim.network.link import Channel, Watchdog, simulate_link
    from p2a.sim.network.teleop import HandDrag, ReleaseDetector, TeleOperator
    from p2a.sim.physics.controller import ControlTerms, TaskSpaceImpedance, orientation_error
    from p2a.sim.physics.panda import PANDA_TORQUE_LIMITS, Panda, RobotModel
    from p2a.sim.physics.pybullet_adapter import PyBullet
    from p2a.sim.physics.reference import PathReference
    from p2a.sim.physics.whiteboard import Ink, Whiteboard, distance_to_polyline
    from p2a.sim.physics.world import World
    from p2a.sim.physics.world_config import WorldConfig
    from p2a.sim.scenarios.base import Scenario, register
    from p2a.sim.scenarios.registry import TakeoverResult, run_active, run_passive, run_spatial
    from p2a.sim.takeover.outcome import Goals
    from p2a.sim.takeover.reach import Reach, check_path
    from p2a.sim.takeover.settings import SettingError


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
