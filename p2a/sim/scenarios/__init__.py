"""The takeover scenarios (passive, active, spatial), the :class:`Scenario` type a new one is
made of, and the registry that runs them by name.

>>> from p2a.sim.scenarios import get, run_passive
>>> get("passive").name, run_passive.__name__
('passive', 'run_passive')
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'Scenario': 'p2a.sim.scenarios.base',
    'register': 'p2a.sim.scenarios.base',
    'get': 'p2a.sim.scenarios.registry',
    'scenarios': 'p2a.sim.scenarios.registry',
    'store_schemas': 'p2a.sim.scenarios.registry',
    'run_active': 'p2a.sim.scenarios.registry',
    'run_passive': 'p2a.sim.scenarios.registry',
    'run_spatial': 'p2a.sim.scenarios.registry',
    'TakeoverResult': 'p2a.sim.scenarios.registry',
    'similarity': 'p2a.sim.scenarios.registry',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
