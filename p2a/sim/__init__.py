"""Simulated Franka Panda drawing on a whiteboard, and the takeover scenarios.

Only :mod:`p2a.sim.pybullet_adapter` imports pybullet.
"""

from .controller import ControlTerms, TaskSpaceImpedance, orientation_error
from .panda import PANDA_TORQUE_LIMITS, Panda, RobotModel
from .pybullet_adapter import PyBullet

__all__ = ["PyBullet", "Panda", "RobotModel", "PANDA_TORQUE_LIMITS", "TaskSpaceImpedance",
           "orientation_error", "ControlTerms"]
