"""Error measures for predicted continuations (numpy in, float out)."""

from __future__ import annotations

import numpy as np

from p2a.geometry.paths import arc_length_resample, path_length
from p2a.validation import as_trajectory

__all__ = ["path_error", "shape_error", "endpoint_error", "path_length"]


def _pair(p_true, p_pred, min_true: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Both curves as (T, d) arrays of one dimension d (2 or 3), or ``ValueError``."""
    a = as_trajectory(p_true, "p_true", min_len=min_true)
    b = as_trajectory(p_pred, "p_pred", min_len=1, dim=a.shape[1])
    return a, b


def path_error(p_true, p_pred) -> float:
    """The paper's E = Σ_i ‖p_i − p̂_i‖ over the samples both have (time-aligned).

    >>> path_error([[0, 0], [1, 0]], [[0, 1], [1, 1], [5, 5]])
    2.0
    """
    a, b = _pair(p_true, p_pred)
    n = min(len(a), len(b))
    return float(np.linalg.norm(a[:n] - b[:n], axis=1).sum())


def shape_error(p_true, p_pred, n: int = 100) -> float:
    """Mean distance between the two curves resampled to ``n`` points by arc length, divided by
    the true curve's path length: scale-free, blind to timing.

    >>> round(shape_error([[0, 0], [1, 0]], [[0, 0.1], [1, 0.1]]), 12)
    0.1
    """
    a, b = _pair(p_true, p_pred, min_true=2)
    length = path_length(a)
    if length <= 0:
        raise ValueError("the true curve does not move: shape error undefined")
    if len(b) == 1:
        b = np.repeat(b, 2, axis=0)
    d = np.linalg.norm(arc_length_resample(a, n) - arc_length_resample(b, n), axis=1)
    return float(d.mean() / length)


def endpoint_error(p_true, p_pred) -> float:
    """‖p_true[-1] − p_pred[-1]‖."""
    a, b = _pair(p_true, p_pred)
    return float(np.linalg.norm(a[-1] - b[-1]))
