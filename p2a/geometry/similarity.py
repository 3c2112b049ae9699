"""Similarity transforms of the plane and of space: s·R·x + t.
"""

from __future__ import annotations

import math

import numpy as np

from p2a.validation import positive


def rotation(angle: float) -> np.ndarray:
    """2x2 rotation matrix for ``angle`` radians (counter-clockwise)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])
class Similarity:
    """``p -> scale * R @ p + translation`` on points of any dimension d (2 or 3).

    ``rotation`` is an angle in radians (planar, counter-clockwise; also accepted as
    ``angle=``) or a proper rotation matrix (d, d) (orthonormal, determinant +1; no
    reflections). A planar similarity keeps
    its angle, so composing and inverting planar ones is exact angle arithmetic.

    ``reflection=True`` (keyword only) makes it an *improper* similarity: ``rotation`` must
    then be an orthonormal (d, d) matrix of determinant −1 (an angle is refused), e.g.
    ``np.diag([1.0, -1.0])``, the mirror y → −y. Composing and inverting keep track of it
    (two reflections compose to a proper similarity); ``reflection`` is False for every
    similarity built without it, whose validation is as before. Only
    ``GeoGP(reflections=True)`` makes such similarities (a mirrored prompt's transform).

    >>> T = Similarity(2.0, np.pi / 2, np.array([1.0, 0.0]))
    >>> T.apply(np.array([[1.0, 0.0]])).round(12)
    array([[1., 2.]])
    >>> np.allclose(T.inverse().apply(T.apply(np.eye(2))), np.eye(2))
    True
    >>> S = Similarity(0.5, np.diag([1.0, -1.0, -1.0]), np.ones(3))   # a half turn about x
    >>> S.dim, S.apply([[0.0, 2.0, 0.0]]).round(12)
    (3, array([[1., 0., 1.]]))
    >>> F = Similarity(2.0, np.diag([1.0, -1.0]), reflection=True)    # mirror y, then scale
    >>> F.apply([[1.0, 1.0]]).round(12), F.compose(F).reflection
    (array([[ 2., -2.]]), False)
    """

    __slots__ = ("scale", "rotation", "translation", "_angle", "reflection")

    def __init__(self, scale: float = 1.0, rotation=0.0, translation=None, *, angle=None,
                 reflection: bool = False):
        object.__setattr__(self, "scale", positive(scale, "scale"))
        if not isinstance(reflection, (bool, np.bool_)):
            raise ValueError(f"reflection must be True or False, got {reflection!r}")
        turn = rotation if angle is None else angle                      # angle=: planar alias
        R, angle = _as_reflection(turn) if reflection else _as_rotation(turn)
        object.__setattr__(self, "rotation", R)
        object.__setattr__(self, "_angle", angle)
        object.__setattr__(self, "reflection", bool(reflection))
        t = np.zeros(len(R)) if translation is None else np.asarray(translation, dtype=np.float64)
        if t.shape != (len(R),) or not np.all(np.isfinite(t)):
            raise ValueError(f"translation must be a finite ({len(R)},) vector, got shape {t.shape}")
        object.__setattr__(self, "translation", t)

    def __setattr__(self, name, value):
        raise AttributeError("Similarity is immutable")

    def __reduce__(self):  # pickle / copy through the constructor (the slots are read-only)
        if self.reflection:
            return (_reflection, (self.scale, self.rotation, self.translation))
        turn = self._angle if self._angle is not None else self.rotation
        return (Similarity, (self.scale, turn, self.translation))

    @classmethod
    def _planar(cls, scale: float, angle: float, translation: np.ndarray) -> Similarity:
        """``Similarity(scale, angle, translation)``, the same to the bit, without the
        constructor's general checks where ``scale`` (> 0) and ``angle`` are finite Python
        floats and ``translation`` a finite float64 (2,) array (it is kept, not copied, as
        the constructor keeps it); the constructor itself otherwise. For callers that build
        many planar similarities at once (a skill library's alignment of every demo)."""
        if not (type(scale) is float and type(angle) is float and type(translation) is np.ndarray
                and translation.dtype == np.float64 and translation.shape == (2,)
                and 0.0 < scale < math.inf and math.isfinite(angle)
                and all(map(math.isfinite, translation.tolist()))):
            return cls(scale, angle, translation)
        self = object.__new__(cls)
        object.__setattr__(self, "scale", scale)
        object.__setattr__(self, "rotation", rotation(angle))
        object.__setattr__(self, "_angle", angle)
        object.__setattr__(self, "reflection", False)
        object.__setattr__(self, "translation", translation)
        return self

    @classmethod
    def identity(cls, dim: int = 2) -> Similarity:
        """The identity on d-dimensional points."""
        return cls(1.0, 0.0 if dim == 2 else np.eye(dim))

    @classmethod
    def about(cls, centre, scale: float = 1.0, rotation=0.0, to=None) -> Similarity:
        """Turn and scale about ``centre`` (d,), then move ``centre`` to ``to`` (default: it
        stays): ``p -> scale R (p − centre) + to``.

        >>> Similarity.about([1.0, 0.0], 2.0, np.pi, to=[0.0, 0.0]).apply([[2.0, 0.0]]).round(12)
        array([[-2.,  0.]])
        """
        c = np.asarray(centre, dtype=np.float64)
        to = c if to is None else np.asarray(to, dtype=np.float64)
        turn = cls(float(scale), rotation)
        return cls(float(scale), rotation, to - turn.matrix @ c)

    @classmethod
    def shift(cls, translation) -> Similarity:
        """The pure translation by ``translation`` (d,)."""
        t = np.asarray(translation, dtype=np.float64)
        return cls(1.0, 0.0 if t.shape == (2,) else np.eye(len(t)), t)

    def __repr__(self):
        turn = f"angle={self._angle!r}" if self._angle is not None else f"rotation={self.rotation.tolist()}"
        mirror = ", reflection=True" if self.reflection else ""
        return f"Similarity(scale={self.scale!r}, {turn}, translation={self.translation.tolist()}{mirror})"

    @property
    def dim(self) -> int:
        """The dimension d of the points it maps."""
        return len(self.rotation)

    @property
    def angle(self) -> float:
        """The rotation angle (rad) of a planar similarity; ``ValueError`` in 3-D. For a
        planar reflection, the turn after the mirror y → −y: R = rotation(angle) · diag(1, −1)."""
        if self._angle is not None:
            return self._angle
        if self.dim != 2:
            raise ValueError("a 3-D similarity has no single angle: use .rotation")
        return float(np.arctan2(self.rotation[1, 0], self.rotation[0, 0]))

    @property
    def matrix(self) -> np.ndarray:
        """The (d, d) linear part ``scale * R``."""
        return self.scale * self.rotation

    def apply(self, points) -> np.ndarray:
        """Map ``(N, d)`` (or ``(d,)``) points."""
        pts = np.asarray(points, dtype=np.float64)
        if pts.shape[-1:] != (self.dim,):
            raise ValueError(f"a {self.dim}-D similarity cannot map points of shape {pts.shape}")
        return pts @ self.matrix.T + self.translation

    def inverse(self) -> Similarity:
        inv_scale = 1.0 / self.scale
        if self._angle is not None:  # exact: rotation(-a) is R(a)ᵀ to the bit
            return Similarity(inv_scale, -self._angle,
                              -inv_scale * rotation(-self._angle) @ self.translation)
        return Similarity(inv_scale, self.rotation.T, -inv_scale * self.rotation.T @ self.translation,
                          reflection=self.reflection)

    def compose(self, other: Similarity) -> Similarity:
        """``self ∘ other``: apply ``other`` first."""
        if other.dim != self.dim:
            raise ValueError(f"cannot compose a {self.dim}-D and a {other.dim}-D similarity")
        both_planar = self._angle is not None and other._angle is not None
        turn = self._angle + other._angle if both_planar else self.rotation @ other.rotation
        return Similarity(self.scale * other.scale, turn, self.apply(other.translation),
                          reflection=self.reflection != other.reflection)

    def as_dict(self) -> dict:
        turn = ({"angle": float(self.angle)} if self.dim == 2
                else {"rotation": [[float(v) for v in row] for row in self.rotation]})
        return {"scale": float(self.scale), **turn,
                "translation": [float(v) for v in self.translation],
                **({"reflection": True} if self.reflection else {})}
def _as_rotation(spec) -> tuple[np.ndarray, float | None]:
    """(R, angle): a planar angle gives its 2x2 matrix and itself; a matrix is checked to be a
    proper rotation (orthonormal to 1e-9, det +1) of dimension 2 or 3, angle None."""
    R = np.asarray(spec, dtype=np.float64)
    if R.ndim == 0:
        angle = float(R)
        if not np.isfinite(angle):
            raise ValueError(f"rotation angle must be finite, got {spec!r}")
        return rotation(angle), angle
    if R.ndim != 2 or R.shape[0] != R.shape[1] or R.shape[0] not in (2, 3):
        raise ValueError(f"rotation must be an angle or a (d, d) matrix, d in (2, 3); got shape {R.shape}")
    if (not np.all(np.isfinite(R)) or not np.allclose(R @ R.T, np.eye(len(R)), atol=1e-9)
            or np.linalg.det(R) < 0):
        raise ValueError("rotation must be a proper rotation matrix (orthonormal, det +1)")
    return R.copy(), None


def _as_reflection(spec) -> tuple[np.ndarray, None]:
    """(R, None) for an improper similarity's ``spec``: an orthonormal (d, d) matrix (to 1e-9)
    of determinant −1, d 2 or 3 (``ValueError`` for anything else, an angle included)."""
    R = np.asarray(spec, dtype=np.float64)
    if (R.ndim != 2 or R.shape[0] != R.shape[1] or R.shape[0] not in (2, 3)
            or not np.all(np.isfinite(R)) or not np.allclose(R @ R.T, np.eye(len(R)), atol=1e-9)
            or np.linalg.det(R) > 0):
        raise ValueError("a reflection (reflection=True) needs an orthonormal (d, d) matrix of "
                         f"determinant -1, d in (2, 3); got {spec!r}")
    return R.copy(), None


def _reflection(scale, rotation, translation) -> Similarity:
    """An improper :class:`Similarity` (how one is unpickled)."""
    return Similarity(scale, rotation, translation, reflection=True)


__all__ = ["Similarity", "rotation"]
