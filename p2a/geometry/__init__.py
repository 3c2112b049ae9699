"""Geometry of (T, d) paths: similarity transforms, arc length, start frames, direction features.

>>> import numpy as np
>>> from p2a.geometry import Similarity, path_length
>>> line = np.array([[0.0, 0.0], [3.0, 4.0]])
>>> path_length(Similarity(scale=2.0, angle=0.5).apply(line))
10.0
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'path_length': 'p2a.geometry.paths',
    'arc_length': 'p2a.geometry.paths',
    'arc_length_resample': 'p2a.geometry.paths',
    'start_heading': 'p2a.geometry.paths',
    'start_frame': 'p2a.geometry.paths',
    'polar_features': 'p2a.geometry.paths',
    'direction_features': 'p2a.geometry.paths',
    'wrap_angle': 'p2a.geometry.paths',
    'Similarity': 'p2a.geometry.similarity',
    'rotation': 'p2a.geometry.similarity',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
