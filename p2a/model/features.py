"""Normalised direction features, sliding windows and the training set D_aug (paper §III).

A trajectory (T, d), d = 2 or 3, in its *demo frame* (origin = the demonstration's first
sample, directions in the demonstration's start frame :func:`p2a.geometry.paths.start_frame`, radii
divided by the demonstration's largest radius) becomes

    ξ̃_k = [r_k / r_max, (u_k + 1) / 2]                                      (T, 1 + d)

with u_k the unit direction of sample k from the origin. In the plane u = (cos θ, sin θ), so
ξ̃ = [r̃, (cos θ + 1)/2, (sin θ + 1)/2], the paper's feature; in space u is a point of the unit
sphere. For ``features="xi+dxi"``, ζ_k = [ξ̃_k, ξ̃_k − ξ̃_{k−1}] (per-step increments, ζ's
increment part is 0 at k = 0). A window at step k stacks ζ_{k−w} … ζ_{k−1}; its target is the
per-step increment ξ̃_k − ξ̃_{k−1}. Per-step increments (velocity × dt) are used throughout, so
the update ξ̂_{k} = ξ̃_{k−1} + μ needs no dt. :class:`FeatureLayout` is the one place this
layout is written down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from p2a.geometry.paths import direction_features

FEATURE_KINDS = ("xi", "xi+dxi")


@dataclass(frozen=True)
class FeatureLayout:
    """The columns of ξ̃ and ζ for trajectories of dimension ``dim`` and features ``kind``.

    ξ̃ has :attr:`n_xi` = 1 + d columns: the radius (column 0), then the direction (columns
    1 … d). ζ has :attr:`n_zeta` columns: ξ̃, then (``"xi+dxi"``) its per-step increment.
    A window of w steps is w · n_zeta GP inputs; the GP has n_xi outputs.

    >>> FeatureLayout(3, "xi+dxi").n_xi, FeatureLayout(3, "xi+dxi").n_zeta, FeatureLayout(2).inputs(10)
    (4, 8, 30)
    """

    dim: int
    kind: str = "xi"

    def __post_init__(self):
        if self.dim not in (2, 3):
            raise ValueError(f"features are defined for 2-D and 3-D trajectories, got d = {self.dim}")
        if self.kind not in FEATURE_KINDS:
            raise ValueError(f"unknown features {self.kind!r}; choose one of {FEATURE_KINDS}")

    @property
    def n_xi(self) -> int:
        return 1 + self.dim

    @property
    def n_zeta(self) -> int:
        return self.n_xi * (2 if self.kind == "xi+dxi" else 1)

    def inputs(self, window: int) -> int:
        """GP input dimension of a window of ``window`` steps."""
        return window * self.n_zeta

    def zeta(self, xi: np.ndarray) -> np.ndarray:
        """ξ̃ (T, n_xi) -> ζ (T, n_zeta)."""
        return step_features(xi, self.kind)

    def zeta_one(self, xi: np.ndarray, prev: np.ndarray, out: np.ndarray) -> None:
        """Write ζ of one new ξ̃ (n_xi,) that follows ``prev`` into ``out`` (n_zeta,)."""
        out[:self.n_xi] = xi
        if self.kind == "xi+dxi":
            out[self.n_xi:] = xi - prev

    @staticmethod
    def renormalised(xi: np.ndarray) -> np.ndarray:
        """One ξ̃ (n_xi,) with its direction put back on the unit sphere (circle) and r̃ ≥ 0:
        a rollout step's feature, which the GP's increment has moved off the sphere."""
        return np.array(renormalised_floats(xi.tolist()))


def renormalised_floats(xi: list[float]) -> list[float]:
    """:meth:`FeatureLayout.renormalised` on Python floats, with the same operations (so
    the same results): a rollout step's three or four numbers, where NumPy's cost per call
    is most of the time."""
    r, *v = xi
    u = [2.0 * a - 1.0 for a in v]
    norm = math.hypot(*u) or 1.0
    return [max(r, 0.0), *[(a / norm + 1.0) / 2.0 for a in u]]


@dataclass(frozen=True)
class FeatureFrame:
    """Where features are measured from: ``origin`` (d,), ``axes`` (d, d) a rotation whose
    columns are the frame's axes (:func:`p2a.geometry.paths.start_frame`), ``r_max`` (> 0).

    >>> from p2a.geometry import rotation
    >>> f = FeatureFrame(np.zeros(2), rotation(0.0), 2.0)
    >>> f.encode(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]]))
    array([[0. , 1. , 0.5],
           [1. , 1. , 0.5],
           [0.5, 0.5, 1. ]])
    >>> np.allclose(f.decode(f.encode(np.array([[1.0, 1.0]]))), [[1.0, 1.0]])
    True
    """

    origin: np.ndarray
    axes: np.ndarray
    r_max: float

    @property
    def dim(self) -> int:
        return len(self.origin)

    def encode(self, points: np.ndarray) -> np.ndarray:
        """``(T, d)`` positions -> ``(T, 1 + d)`` normalised features ξ̃."""
        r, u = direction_features(points, self.origin, self.axes)
        return np.concatenate([(r / self.r_max)[:, None], (u + 1) / 2], axis=1)

    def local(self, xi: np.ndarray) -> np.ndarray:
        """``(T, 1 + d)`` features -> ``(T, d)`` offsets from the origin in the frame's axes,
        r̄ · u/|u| with u = 2 ξ̃[1:] − 1 (a direction off the sphere is read as its projection)."""
        u = 2 * xi[:, 1:] - 1
        norm = np.hypot.reduce(u, axis=1)
        norm = np.where(norm > 0, norm, 1.0)
        return (xi[:, 0] * self.r_max / norm)[:, None] * u

    def decode(self, xi: np.ndarray) -> np.ndarray:
        """``(T, 1 + d)`` features -> ``(T, d)`` positions: the exact inverse of :meth:`encode`,
        p = origin + axes · r̄ u/|u|."""
        return self.origin + self.local(xi) @ self.axes.T


def step_features(xi: np.ndarray, kind: str) -> np.ndarray:
    """ξ̃ ``(T, 1 + d)`` -> ζ ``(T, 1 + d)`` or ``(T, 2 (1 + d))`` depending on ``kind``."""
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
    """D_aug from one trajectory's features: inputs ``(T − w, w·n_zeta)``, targets
    ``(T − w, n_xi)`` with target_k = ξ̃_k − ξ̃_{k−1} for k = w … T − 1."""
    zeta = step_features(xi, kind)
    X = windows(zeta, w)[:-1]
    Y = xi[w:] - xi[w - 1:-1]
    return X, Y
