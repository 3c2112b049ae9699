"""Normalised polar features, sliding windows and the training set D_aug (DESIGN.md §2).

A trajectory in its *demo frame* (origin = the demonstration's first sample, angles from the
demonstration's start heading, radii divided by the demonstration's largest radius) becomes

    ξ̃_k = [r_k / r_max, (cos θ_k + 1) / 2, (sin θ_k + 1) / 2]              (T, 3)

and, for ``features="xi+dxi"``, ζ_k = [ξ̃_k, ξ̃_k − ξ̃_{k−1}] (per-step increments, ζ's increment
part is 0 at k = 0). A window at step k stacks ζ_{k−w} … ζ_{k−1}; its target is the per-step
increment ξ̃_k − ξ̃_{k−1}. Per-step increments (velocity × dt) are used throughout, so the
update ξ̂_{k} = ξ̃_{k−1} + μ needs no dt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2a.geometry import polar_features, rotation

FEATURE_KINDS = ("xi", "xi+dxi")


@dataclass(frozen=True)
class FeatureFrame:
    """Where features are measured from: ``origin`` (2,), ``heading`` (rad), ``r_max`` (> 0).

    >>> f = FeatureFrame(np.zeros(2), 0.0, 2.0)
    >>> f.encode(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]]))
    array([[0. , 1. , 0.5],
           [1. , 1. , 0.5],
           [0.5, 0.5, 1. ]])
    >>> np.allclose(f.decode(f.encode(np.array([[1.0, 1.0]]))), [[1.0, 1.0]])
    True
    """

    origin: np.ndarray
    heading: float
    r_max: float

    def encode(self, points: np.ndarray) -> np.ndarray:
        """``(T, 2)`` positions -> ``(T, 3)`` normalised features ξ̃."""
        r, th = polar_features(points, self.origin, self.heading)
        return np.stack([r / self.r_max, (np.cos(th) + 1) / 2, (np.sin(th) + 1) / 2], axis=1)

    def decode(self, xi: np.ndarray) -> np.ndarray:
        """``(T, 3)`` features -> ``(T, 2)`` positions: the exact inverse of :meth:`encode`,
        p = origin + R(heading) · r̄ [cos θ̄, sin θ̄] with θ̄ = atan2(2 s̃ − 1, 2 c̃ − 1)."""
        r = xi[:, 0] * self.r_max
        th = np.arctan2(2 * xi[:, 2] - 1, 2 * xi[:, 1] - 1)
        local = np.stack([r * np.cos(th), r * np.sin(th)], axis=1)
        return self.origin + local @ rotation(self.heading).T


def project_to_circle(xi: np.ndarray) -> np.ndarray:
    """Put the (cos, sin) part of features back on the unit circle and clip r̃ at 0."""
    out = np.array(xi, dtype=np.float64, copy=True)
    c, s = 2 * out[..., 1] - 1, 2 * out[..., 2] - 1
    n = np.hypot(c, s)
    n = np.where(n > 0, n, 1.0)
    out[..., 1] = (c / n + 1) / 2
    out[..., 2] = (s / n + 1) / 2
    out[..., 0] = np.maximum(out[..., 0], 0.0)
    return out


def step_features(xi: np.ndarray, kind: str) -> np.ndarray:
    """ξ̃ ``(T, 3)`` -> ζ ``(T, 3)`` or ``(T, 6)`` depending on ``kind``."""
    if kind == "xi":
        return xi
    if kind == "xi+dxi":
        d = np.zeros_like(xi)
        d[1:] = xi[1:] - xi[:-1]
        return np.concatenate([xi, d], axis=1)
    raise ValueError(f"unknown features {kind!r}; choose one of {FEATURE_KINDS}")


def windows(zeta: np.ndarray, w: int) -> np.ndarray:
    """Sliding windows: row j (for step k = w + j) is ζ_{k−w} … ζ_{k−1} flattened.

    ``(T, d)`` -> ``(T − w + 1, w·d)``; the last row is the window that predicts step T.
    """
    T, d = zeta.shape
    if T < w:
        raise ValueError(f"need at least window={w} samples, got {T}")
    idx = np.arange(T - w + 1)[:, None] + np.arange(w)[None, :]
    return zeta[idx].reshape(T - w + 1, w * d)


def dataset(xi: np.ndarray, w: int, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """D_aug from one trajectory's features: inputs ``(T − w, w·d)``, targets ``(T − w, 3)``
    with target_k = ξ̃_k − ξ̃_{k−1} for k = w … T − 1."""
    zeta = step_features(xi, kind)
    X = windows(zeta, w)[:-1]
    Y = xi[w:] - xi[w - 1:-1]
    return X, Y
