"""The takeover scenarios (passive, active, spatial) and the registry that runs them by name.

>>> from p2a.sim.scenarios import run_passive, run_active, run_spatial
>>> run_passive.__name__, run_active.__name__, run_spatial.__name__
('run_passive', 'run_active', 'run_spatial')
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'run_active': 'p2a.sim.scenarios.active',
    'run_passive': 'p2a.sim.scenarios.passive',
    'TakeoverResult': 'p2a.sim.scenarios.registry',
    'run_spatial': 'p2a.sim.scenarios.registry',
    'similarity': 'p2a.sim.scenarios.registry',
    'PASSIVE': 'p2a.sim.scenarios.registry',
    'ACTIVE': 'p2a.sim.scenarios.registry',
    'SPATIAL': 'p2a.sim.scenarios.registry',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
