"""The peers GeoGP is compared with: replay, Cartesian GP, DMP, ProMP and multi-reference replay,
and the :class:`~p2a.predictors.base.Predictor` protocol they and GeoGP satisfy (a new
predictor is one class with ``fit`` and ``predict``, docs/extending.md).

>>> from p2a.datasets.demos import load_demo
>>> from p2a.predictors import ProcrustesReplay
>>> demo = load_demo("s")
>>> ProcrustesReplay().fit(demo).predict(demo[:80]).steps == len(demo) - 80
True
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'Predictor': 'p2a.predictors.base',
    'check_predictor': 'p2a.predictors.base',
    'as_renditions': 'p2a.predictors.base',
    'with_info': 'p2a.predictors.base',
    'CartesianGP': 'p2a.predictors.cartesian_gp',
    'PeerPrediction': 'p2a.predictors.dmp',
    'DMPPeer': 'p2a.predictors.dmp',
    'MultiReferenceReplay': 'p2a.predictors.multi_reference_replay',
    'ProMPPeer': 'p2a.predictors.promp',
    'ProcrustesReplay': 'p2a.predictors.replay',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
