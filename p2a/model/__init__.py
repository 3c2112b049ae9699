"""GeoGP: its settings and presets, features, the rollout, and few-shot renditions.

>>> from p2a.datasets.demos import load_demo
>>> from p2a.model import GeoGP
>>> demo = load_demo("s")
>>> GeoGP().fit(demo).predict(1.5 * demo[:80]).positions.shape[1]
2
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'FeatureLayout': 'p2a.model.features',
    'renormalised_floats': 'p2a.model.features',
    'FeatureFrame': 'p2a.model.features',
    'step_features': 'p2a.model.features',
    'windows': 'p2a.model.features',
    'dataset': 'p2a.model.features',
    'GeoGP': 'p2a.model.geogp',
    'split_renditions': 'p2a.model.geogp',
    'GeoGPConfig': 'p2a.model.presets',
    'config_from': 'p2a.model.presets',
    'config_of_state': 'p2a.model.presets',
    'check_renditions': 'p2a.model.renditions',
    'combine': 'p2a.model.renditions',
    'rendition_calibration': 'p2a.model.renditions',
    'rendition_weights': 'p2a.model.renditions',
    'FeatureStep': 'p2a.model.rollout',
    'ReplayGuard': 'p2a.model.rollout',
    'PositionDecoder': 'p2a.model.rollout',
    'position_variance': 'p2a.model.rollout',
    'EndTest': 'p2a.model.rollout',
    'end_phase': 'p2a.model.rollout',
    'approach_end': 'p2a.model.rollout',
    'land': 'p2a.model.rollout',
    'prompt_noise': 'p2a.model.rollout',
    'denoise': 'p2a.model.rollout',
    'resample_like': 'p2a.model.rollout',
    'retime': 'p2a.model.rollout',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
