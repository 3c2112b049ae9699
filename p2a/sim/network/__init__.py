"""The teleoperation link: packets, channel, watchdog, the tele-operator and the remote phase.

>>> from p2a.sim.network import Channel
>>> ch = Channel(latency=0.05, jitter=0.0, loss=0.0, seed=0)
>>> type(ch).__name__
'Channel'
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'Packet': 'p2a.sim.network.link',
    'Channel': 'p2a.sim.network.link',
    'Watchdog': 'p2a.sim.network.link',
    'LinkRun': 'p2a.sim.network.link',
    'simulate_link': 'p2a.sim.network.link',
    'Teleoperation': 'p2a.sim.network.remote',
    'teleoperate': 'p2a.sim.network.remote',
    'TeleOperator': 'p2a.sim.network.teleop',
    'RemoteLink': 'p2a.sim.network.teleop',
    'HandDrag': 'p2a.sim.network.teleop',
    'ReleaseDetector': 'p2a.sim.network.teleop',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
