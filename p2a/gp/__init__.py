"""The Gaussian processes under GeoGP: kernels, training, the model set, cached predictors, local experts.

>>> import numpy as np
>>> from p2a.gp import GPModelSet
>>> X = np.linspace(0, 1, 30)[:, None]
>>> gps = GPModelSet(lengthscale=0.3).fit(X, np.c_[np.sin(3 * X[:, 0])])
>>> mean, var = gps.predict(X[:2]); mean.shape
(2, 1)
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'input_spacing': 'p2a.gp.cached',
    'CachedPredictor': 'p2a.gp.cached',
    'StackedPredictors': 'p2a.gp.cached',
    'LocalExperts': 'p2a.gp.experts',
    'ExpertStepper': 'p2a.gp.experts',
    'expert_ranges': 'p2a.gp.experts',
    'check_layout': 'p2a.gp.experts',
    'make_kernel': 'p2a.gp.kernels',
    'RBFMarginalLikelihood': 'p2a.gp.mll',
    'NotPositiveDefinite': 'p2a.gp.mll',
    'GPModelSet': 'p2a.gp.model_set',
    'TrainSettings': 'p2a.gp.training',
    'flush_denormals': 'p2a.gp.training',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
