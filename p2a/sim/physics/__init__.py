"""The simulated world: the PyBullet adapter (the one module that imports pybullet), the Panda, its
controller, the whiteboard, reference paths, rendering.

>>> from p2a.sim.physics import World
>>> with World() as w:
...     w.place([0.0, 0.0])
...     bool(w.board.touching(w.robot.pen_pose()[0]))
True
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'TaskSpaceImpedance': 'p2a.sim.physics.controller',
    'orientation_error': 'p2a.sim.physics.controller',
    'ControlTerms': 'p2a.sim.physics.controller',
    'GainMatrix': 'p2a.sim.physics.controller',
    'Z_LAYOUT': 'p2a.sim.physics.controller',
    'Panda': 'p2a.sim.physics.panda',
    'RobotModel': 'p2a.sim.physics.panda',
    'PANDA_TORQUE_LIMITS': 'p2a.sim.physics.panda',
    'PyBullet': 'p2a.sim.physics.pybullet_adapter',
    'PathReference': 'p2a.sim.physics.reference',
    'board_png': 'p2a.sim.physics.render',
    'Video': 'p2a.sim.physics.render',
    'control_step_timings': 'p2a.sim.physics.timing',
    'Whiteboard': 'p2a.sim.physics.whiteboard',
    'Ink': 'p2a.sim.physics.whiteboard',
    'distance_to_polyline': 'p2a.sim.physics.whiteboard',
    'World': 'p2a.sim.physics.world',
    'WorldConfig': 'p2a.sim.physics.world',
    'INK_COLOURS': 'p2a.sim.physics.world',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
