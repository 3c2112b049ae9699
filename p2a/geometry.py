"""Similarity transforms (2-D and 3-D), direction features about the first sample, the start
frame, and the alignment strategies that find the similarity mapping a demonstration onto a
prompt.

Everything here is equivariant by construction: moving, turning or scaling the prompt moves,
turns or scales the similarity found, and nothing else.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from p2a.validation import as_trajectory, positive, positive_int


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

    >>> T = Similarity(2.0, np.pi / 2, np.array([1.0, 0.0]))
    >>> T.apply(np.array([[1.0, 0.0]])).round(12)
    array([[1., 2.]])
    >>> np.allclose(T.inverse().apply(T.apply(np.eye(2))), np.eye(2))
    True
    >>> S = Similarity(0.5, np.diag([1.0, -1.0, -1.0]), np.ones(3))   # a half turn about x
    >>> S.dim, S.apply([[0.0, 2.0, 0.0]]).round(12)
    (3, array([[1., 0., 1.]]))
    """

    __slots__ = ("scale", "rotation", "translation", "_angle")

    def __init__(self, scale: float = 1.0, rotation=0.0, translation=None, *, angle=None):
        object.__setattr__(self, "scale", positive(scale, "scale"))
        R, angle = _as_rotation(rotation if angle is None else angle)   # angle=: planar alias
        object.__setattr__(self, "rotation", R)
        object.__setattr__(self, "_angle", angle)
        t = np.zeros(len(R)) if translation is None else np.asarray(translation, dtype=np.float64)
        if t.shape != (len(R),) or not np.all(np.isfinite(t)):
            raise ValueError(f"translation must be a finite ({len(R)},) vector, got shape {t.shape}")
        object.__setattr__(self, "translation", t)

    def __setattr__(self, name, value):
        raise AttributeError("Similarity is immutable")

    def __reduce__(self):  # pickle / copy through the constructor (the slots are read-only)
        turn = self._angle if self._angle is not None else self.rotation
        return (Similarity, (self.scale, turn, self.translation))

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
        return f"Similarity(scale={self.scale!r}, {turn}, translation={self.translation.tolist()})"

    @property
    def dim(self) -> int:
        """The dimension d of the points it maps."""
        return len(self.rotation)

    @property
    def angle(self) -> float:
        """The rotation angle (rad) of a planar similarity; ``ValueError`` in 3-D."""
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
        return Similarity(inv_scale, self.rotation.T, -inv_scale * self.rotation.T @ self.translation)

    def compose(self, other: Similarity) -> Similarity:
        """``self ∘ other``: apply ``other`` first."""
        if other.dim != self.dim:
            raise ValueError(f"cannot compose a {self.dim}-D and a {other.dim}-D similarity")
        both_planar = self._angle is not None and other._angle is not None
        turn = self._angle + other._angle if both_planar else self.rotation @ other.rotation
        return Similarity(self.scale * other.scale, turn, self.apply(other.translation))

    def as_dict(self) -> dict:
        turn = ({"angle": float(self.angle)} if self.dim == 2
                else {"rotation": [[float(v) for v in row] for row in self.rotation]})
        return {"scale": float(self.scale), **turn,
                "translation": [float(v) for v in self.translation]}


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


def path_length(points: np.ndarray) -> float:
    """Sum of segment lengths of a ``(T, d)`` polyline."""
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length ``(T,)`` of a ``(T, d)`` polyline, starting at 0."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])


def arc_length_resample(points: np.ndarray, n: int) -> np.ndarray:
    """Resample a ``(T, d)`` polyline to ``n`` points equally spaced along its length."""
    s = arc_length(points)
    if s[-1] <= 0:
        return np.repeat(points[:1], n, axis=0)
    keep = np.concatenate([[True], np.diff(s) > 0])  # repeated samples: interp needs rising s
    s, points = s[keep], points[keep]
    u = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(u, s, points[:, j]) for j in range(points.shape[1])], axis=1)


def _start_chord(points: np.ndarray, samples: int) -> np.ndarray:
    """The mean chord (d,) from the first sample to the next ``samples`` samples; if those
    have not left the start yet (a pen that rests before it moves), more are taken until the
    chord is longer than 1e-6 of the path length."""
    total = path_length(points)
    if total <= 0:
        raise ValueError("cannot find a heading: the trajectory does not move")
    n = min(samples, len(points) - 1)
    while True:
        chord = (points[1:n + 1] - points[0]).mean(axis=0)
        if np.hypot.reduce(chord) > 1e-6 * total or n >= len(points) - 1:
            return chord
        n += 1


def start_heading(points: np.ndarray, samples: int = 3) -> float:
    """Direction (rad) of the mean chord from the first sample of a planar ``points`` (T, 2)
    to the next ``samples`` samples (more while the pen rests), so the heading is defined
    whenever the trajectory moves at all."""
    if points.shape[1] != 2:
        raise ValueError(f"a heading angle is planar; got points of shape {points.shape}")
    chord = _start_chord(points, samples)
    return float(np.arctan2(chord[1], chord[0]))


def start_frame(points: np.ndarray, samples: int = 3) -> np.ndarray:
    """The trajectory's own frame at its start: a rotation (d, d) whose columns are its axes.

    Planar: ``rotation(start_heading)``. Spatial: axis 1 is the start heading (the mean start
    chord); axis 2 points from that line to the first later sample that leaves it by more
    than 1e-3 of the trajectory's largest distance from its start (the first turn out of
    the heading); axis 3 = axis 1 × axis 2. Built from the trajectory alone, it turns with
    it: ``start_frame(s·R·p + t) = R · start_frame(p)``. A straight trajectory has no such
    sample: axis 2 is then the world axis least aligned with the heading (every point lies on
    axis 1 then, so the features do not depend on that choice).

    >>> helix = np.c_[np.cos(np.linspace(0, 6, 80)), np.sin(np.linspace(0, 6, 80)), np.linspace(0, 1, 80)]
    >>> F = start_frame(helix)
    >>> np.allclose(F @ F.T, np.eye(3)), round(float(np.linalg.det(F)), 12)
    (True, 1.0)
    """
    if points.shape[1] == 2:
        return rotation(start_heading(points, samples))
    chord = _start_chord(points, samples)
    e1 = chord / np.linalg.norm(chord)
    rel = points - points[0]
    perp = rel - np.outer(rel @ e1, e1)
    off = np.linalg.norm(perp, axis=1)
    far = np.flatnonzero(off > 1e-3 * np.linalg.norm(rel, axis=1).max())
    if len(far):
        e2 = perp[far[0]] / off[far[0]]
    else:
        axis = np.eye(len(e1))[int(np.argmin(np.abs(e1)))]
        e2 = axis - (axis @ e1) * e1
        e2 /= np.linalg.norm(e2)
    return np.column_stack([e1, e2, np.cross(e1, e2)])


def polar_features(points: np.ndarray, origin: np.ndarray, heading: float) -> tuple[np.ndarray, np.ndarray]:
    """Radius ``r`` and angle ``theta`` of planar ``points`` (T, 2) about ``origin``, the angle
    measured from ``heading`` (not from the x axis, which is what makes it rotation invariant).

    Returns ``(r, theta)``, each ``(T,)``. At the origin itself theta is 0 (the heading).
    """
    d = (points - origin) @ rotation(-heading).T
    r = np.hypot(d[:, 0], d[:, 1])
    theta = np.where(r > 0, np.arctan2(d[:, 1], d[:, 0]), 0.0)
    return r, theta


def direction_features(points: np.ndarray, origin: np.ndarray,
                       frame: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Radius ``r`` (T,) and unit direction ``u`` (T, d) of ``points`` (T, d) about ``origin``,
    in the axes of ``frame`` (d, d) (:func:`p2a.geometry.start_frame`). In the plane
    u = (cos θ, sin θ) of :func:`polar_features`' angle.

    Where a sample is at the origin (r ≤ 1e-9 of the largest r: a closed curve's last sample
    back at its start, or the first sample), its direction is undefined — rounding noise of
    the coordinates, which a turned copy would read differently. It takes the previous
    sample's direction instead (the frame's first axis if there is none), so the features
    are continuous along the path and exactly invariant.

    >>> r, u = direction_features(np.array([[0.0, 2.0, 0.0], [1e-17, 0.0, 0.0]]), np.zeros(3), np.eye(3))
    >>> r.round(12), u
    (array([2., 0.]), array([[0., 1., 0.],
           [0., 1., 0.]]))
    """
    d = (points - origin) @ frame
    r = np.hypot.reduce(d, axis=1)
    at_origin = r <= 1e-9 * r.max() if len(r) else r > 0
    if len(frame) == 2:  # through the angle, as the paper writes it (and as v0.1 computed it)
        theta = np.where(r > 0, np.arctan2(d[:, 1], d[:, 0]), 0.0)
        u = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    else:
        u = d / np.where(r > 0, r, 1.0)[:, None]
    if at_origin.any():
        last = np.maximum.accumulate(np.where(at_origin, -1, np.arange(len(r))))
        u = np.where((last >= 0)[:, None], u[np.maximum(last, 0)], np.eye(len(frame))[0])
    return r, u


def wrap_angle(a):
    """Wrap angles to ``(-pi, pi]``."""
    return np.angle(np.exp(1j * np.asarray(a)))


# --------------------------------------------------------------------------------------------
# Alignment strategies: demo frame -> prompt frame
# --------------------------------------------------------------------------------------------

@dataclass
class Alignment:
    """What an alignment strategy found.

    ``transform`` maps the demonstration's frame onto the prompt's; ``residual`` is a
    scale-free misfit (0 for an exact moved prefix); the prompt corresponds to the
    ``matched_length`` demo samples from ``matched_start`` (0: a prefix) up to
    :attr:`matched_end`; ``score`` is what a skill library ranks skills by (lower is better:
    the residual plus any prior the strategy adds; the residual if it adds none); ``info``
    holds strategy details for plots.
    """

    transform: Similarity
    residual: float  # mean distance of corresponding points / the prompt's path length
    matched_length: int
    info: dict = field(default_factory=dict)
    matched_start: int = 0
    score: float | None = None

    def __post_init__(self):
        self.score = float(self.residual if self.score is None else self.score)

    @property
    def matched_end(self) -> int:
        """Index after the last matched demo sample: where the continuation starts."""
        return self.matched_start + self.matched_length


class AlignmentStrategy:
    """The alignment protocol: a strategy has a ``name`` and maps a demonstration and a
    prompt to an :class:`Alignment`; a new strategy is one subclass with :meth:`align`
    (and, to batch a library's classification, :meth:`align_many`), registered with
    :func:`register_alignment` so configs can name it.

    >>> class Identity(AlignmentStrategy):
    ...     name = "identity"
    ...     def align(self, demo, prompt):
    ...         n = min(len(demo), len(prompt))
    ...         misfit = np.linalg.norm(demo[:n] - prompt[:n], axis=1).mean() / path_length(prompt)
    ...         return Alignment(Similarity.identity(demo.shape[1]), float(misfit), n)
    >>> register_alignment(Identity)
    >>> make_alignment("identity").align_many([np.eye(2)], np.eye(2))[0].score
    0.0
    """

    name = "abstract"

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        raise NotImplementedError

    def align_many(self, demos: list[np.ndarray], prompt: np.ndarray) -> list[Alignment]:
        """``prompt`` aligned with each of ``demos`` (one by one unless overridden)."""
        return [self.align(d, prompt) for d in demos]


class PaperAlignment(AlignmentStrategy):
    """The paper's alignment: rotation from the start headings, scale λ from checkpoints.

    Checkpoints are ``checkpoints`` demo samples evenly spaced in time. Checkpoint i (demo
    sample ǩ_i, angle θ̌_i about the demo's start, radius ř_i) counts as reached once the prompt
    has ǩ_i samples (the paper's C(t_k)); its prompt partner is the sample within
    ±``tolerance``·ǩ_i of ǩ_i whose angle (about the prompt's start, from its own heading) is
    closest to θ̌_i — the paper's use of the angle's invariance under scaling. λ is the mean of
    r/ř over the reached checkpoints whose ř is at least 5 % of the demo's largest radius.

    Fallback before the first checkpoint (or if none is usable): λ is the ratio of the prompt's
    radius at its last sample to the demo's radius at the same sample index, a one-point
    checkpoint at "now".

    >>> demo = np.c_[np.linspace(0, 1, 50), np.sin(np.linspace(0, 3, 50))]
    >>> a = PaperAlignment().align(demo, 2 * demo[:30] + 1)
    >>> round(a.transform.scale, 6)
    2.0
    """

    name = "paper"

    def __init__(self, heading_samples: int = 3, checkpoints: int = 10, tolerance: float = 0.25):
        self.heading_samples = positive_int(heading_samples, "heading_samples")
        self.checkpoints = positive_int(checkpoints, "checkpoints")
        self.tolerance = positive(tolerance, "checkpoint tolerance")

    def checkpoint_indices(self, n_demo: int) -> np.ndarray:
        idx = np.round(np.arange(1, self.checkpoints + 1) * (n_demo - 1) / self.checkpoints)
        return np.unique(idx.astype(int))

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        if demo.shape[1] != 2:
            raise ValueError("the paper's alignment is planar (heading angles); "
                             "use alignment 'procrustes' for 3-D skills")
        hd = start_heading(demo, self.heading_samples)
        hp = start_heading(prompt, self.heading_samples)
        rd, thd = polar_features(demo, demo[0], hd)
        rp, thp = polar_features(prompt, prompt[0], hp)
        k = len(prompt)
        ratios, used = [], []
        for ci in self.checkpoint_indices(len(demo)):
            if ci > k - 1 or rd[ci] < 0.05 * rd.max():
                continue
            lo = max(1, int(np.floor(ci * (1 - self.tolerance))))
            hi = min(k - 1, int(np.ceil(ci * (1 + self.tolerance))))
            j = lo + int(np.argmin(np.abs(wrap_angle(thp[lo:hi + 1] - thd[ci]))))
            ratios.append(rp[j] / rd[ci])
            used.append((int(ci), j))
        if ratios:
            lam = float(np.mean(ratios))
            fallback = False
        else:
            j = min(k, len(demo)) - 1
            if rd[j] <= 0 or rp[j] <= 0:
                raise ValueError("prompt too short to estimate the scale: it has not left its start")
            lam = float(rp[j] / rd[j])
            fallback = True
        angle = hp - hd
        t = prompt[0] - lam * rotation(angle) @ demo[0]
        T = Similarity(lam, angle, t)
        n = min(k, len(demo))
        misfit = np.linalg.norm(prompt[:n] - T.apply(demo[:n]), axis=1).mean()
        residual = float(misfit / max(path_length(prompt), 1e-300))
        return Alignment(T, residual, n, {
            "alignment": self.name, "checkpoints": used, "fallback": fallback,
            "heading_demo": hd, "heading_prompt": hp, "scale": lam})


class _PlanarFits:
    """Least-squares similarities of many planar candidates onto one prompt, in closed form:
    in complex numbers ``a = Σ conj(u) z / Σ |u|²`` for centred candidate points u and
    prompt points z (scale |a|, angle arg a)."""

    def __init__(self, z: np.ndarray):
        self.z = z[:, 0] + 1j * z[:, 1]
        self.zc = self.z - self.z.mean()
        if np.sum(np.abs(self.zc) ** 2) <= 0:
            raise ValueError("prompt does not move")

    def fit(self, u: np.ndarray) -> np.ndarray:
        """Candidates ``u`` (C, m, 2) -> relative residuals (C,); keeps the fits for
        :meth:`similarity` and :meth:`mean_distance`."""
        u = u[..., 0] + 1j * u[..., 1]
        self.u_mean = u.mean(axis=1)
        uc = u - self.u_mean[:, None]
        self.a = np.sum(np.conj(uc) * self.zc, axis=1) / np.sum(np.abs(uc) ** 2, axis=1)
        self.err = self.zc - self.a[:, None] * uc
        res = np.sum(np.abs(self.err) ** 2, axis=1) / np.sum(np.abs(self.zc) ** 2)
        return np.sqrt(np.maximum(res, 0.0))

    def similarity(self, i: int) -> Similarity:
        shift = self.z.mean() - self.a[i] * self.u_mean[i]
        return Similarity(float(np.abs(self.a[i])), float(np.angle(self.a[i])),
                          np.array([shift.real, shift.imag]))

    def mean_distance(self, i: int) -> float:
        return float(np.abs(self.err[i]).mean())


class _SpatialFits:
    """Least-squares similarities (rotation, no reflection) of many candidates in space onto
    one prompt: Umeyama's closed form, one SVD of the 3x3 cross-covariance per candidate
    (S. Umeyama, IEEE TPAMI 13(4), 1991)."""

    def __init__(self, z: np.ndarray):
        self.z_mean = z.mean(axis=0)
        self.zc = z - self.z_mean
        if np.sum(self.zc ** 2) <= 0:
            raise ValueError("prompt does not move")

    def fit(self, u: np.ndarray) -> np.ndarray:
        """Candidates ``u`` (C, m, 3) -> relative residuals (C,)."""
        self.u_mean = u.mean(axis=1)
        uc = u - self.u_mean[:, None, :]
        cov = np.einsum("mi,cmj->cij", self.zc, uc)               # Σ z uᵀ per candidate
        U, S, Vt = np.linalg.svd(cov)
        flip = np.ones((len(u), 3))
        flip[:, 2] = np.sign(np.linalg.det(U @ Vt))
        flip[flip == 0] = 1.0
        self.R = U @ (flip[:, :, None] * Vt)
        self.scale = np.sum(S * flip, axis=1) / np.maximum(np.sum(uc ** 2, axis=(1, 2)), 1e-300)
        self.err = self.zc - self.scale[:, None, None] * np.einsum("cij,cmj->cmi", self.R, uc)
        return np.sqrt(np.sum(self.err ** 2, axis=(1, 2)) / np.sum(self.zc ** 2))

    def similarity(self, i: int) -> Similarity:
        scale = max(float(self.scale[i]), 1e-300)
        return Similarity(scale, self.R[i], self.z_mean - scale * self.R[i] @ self.u_mean[i])

    def mean_distance(self, i: int) -> float:
        return float(np.linalg.norm(self.err[i], axis=1).mean())


class ProcrustesAlignment(AlignmentStrategy):
    """Similarity from the best-matching demonstration prefix (Umeyama, no reflection; 2-D
    and 3-D).

    With ``pace_range`` ρ only prefixes of k/ρ … k·ρ samples are candidates for a k-sample
    prompt: a tempo prior for prompts sampled in time (20 Hz streams), which keeps a short,
    featureless prefix blown up many times from matching a long prompt; ``pace_weight`` w
    adds w·log²(L/k) to the residual of a prefix of L samples. With ``tempo_range`` τ ≥ ρ,
    prefixes of k/τ … k·τ samples are candidates too, for a prompt drawn at another pace, but
    one outside k/ρ … k·ρ must earn it: its residual counts ``tempo_factor`` times, plus the
    penalty at the range's edge, w·log²ρ. A featureless prompt, which fits many lengths about
    equally, so keeps a length near its own, and a shaped one drawn twice as fast still finds
    its prefix.

    The prompt and every candidate demo prefix are resampled by arc length to the same
    ``points`` samples; for each prefix the least-squares similarity has a closed form (in
    complex numbers, ``a = Σ conj(u) z / Σ |u|²`` for centred demo points u and prompt points
    z; in space one SVD each, :class:`_SpatialFits`); the prefix with the smallest relative
    residual wins. Vectorised over all prefixes.

    >>> demo = np.c_[np.linspace(0, 1, 60), np.sin(np.linspace(0, 4, 60))]
    >>> a = ProcrustesAlignment().align(demo, 3 * demo[:25] @ rotation(1.0).T)
    >>> a.matched_length, round(a.transform.scale, 6), round(a.transform.angle, 6)
    (25, 3.0, 1.0)
    """

    name = "procrustes"

    def __init__(self, points: int = 64, min_length: int = 3, stride: int = 4,
                 pace_range: float | None = None, pace_weight: float = 0.0,
                 segments: bool = False, start_weight: float = 0.0, start_penalty: float = 0.0,
                 coarse_points: int | None = None, start_stride: int | None = None,
                 refine_top: int | None = None, start_factor: float = 1.0,
                 tempo_range: float | None = None, tempo_factor: float = 2.0):
        self.points = positive_int(points, "procrustes points", minimum=3)
        self.coarse_points = (self.points if coarse_points is None
                              else positive_int(coarse_points, "coarse_points", minimum=3))
        self.start_stride = None if start_stride is None else positive_int(start_stride, "start_stride")
        self.refine_top = None if refine_top is None else positive_int(refine_top, "refine_top")
        self.min_length = positive_int(min_length, "min_length", minimum=2)
        self.stride = positive_int(stride, "stride")
        if pace_range is not None and positive(pace_range, "pace_range") < 1:
            raise ValueError(f"pace_range must be >= 1, got {pace_range!r}")
        self.pace_range = None if pace_range is None else float(pace_range)
        self.pace_weight = float(pace_weight)
        if not np.isfinite(self.pace_weight) or self.pace_weight < 0:
            raise ValueError(f"pace_weight must be >= 0, got {pace_weight!r}")
        self.segments = bool(segments)
        self.start_weight = float(start_weight)
        if not np.isfinite(self.start_weight) or self.start_weight < 0:
            raise ValueError(f"start_weight must be >= 0, got {start_weight!r}")
        self.start_penalty = float(start_penalty)
        if not np.isfinite(self.start_penalty) or self.start_penalty < 0:
            raise ValueError(f"start_penalty must be >= 0, got {start_penalty!r}")
        self.start_factor = float(start_factor)
        if not np.isfinite(self.start_factor) or self.start_factor < 1:
            raise ValueError(f"start_factor must be >= 1, got {start_factor!r}")
        self.tempo_range = None if tempo_range is None else positive(tempo_range, "tempo_range")
        if self.tempo_range is not None and (self.pace_range is None
                                             or self.tempo_range < self.pace_range):
            raise ValueError(f"tempo_range needs a pace_range and must be >= it, got "
                             f"tempo_range={tempo_range!r}, pace_range={pace_range!r}")
        self.tempo_factor = float(tempo_factor)
        if not np.isfinite(self.tempo_factor) or self.tempo_factor < 1:
            raise ValueError(f"tempo_factor must be >= 1, got {tempo_factor!r}")

    def _paced(self, lengths: np.ndarray, k: int) -> np.ndarray:
        """Prefix lengths within a factor ``pace_range`` (``tempo_range`` when set) of the
        prompt's k samples (a prompt sampled in time at the demo's rate and drawn at up to that
        many times its tempo); the nearest length if none is."""
        if self.pace_range is None:
            return lengths
        reach = self.pace_range if self.tempo_range is None else self.tempo_range
        keep = lengths[(lengths >= k / reach) & (lengths <= k * reach)]
        if len(keep):
            return keep
        return lengths[[int(np.argmin(np.abs(np.log(lengths / k))))]]

    def _prompt(self, prompt, points: int | None = None) -> _PlanarFits | _SpatialFits:
        """The least-squares fitter for ``prompt`` resampled to ``points`` (default
        ``self.points``) samples by arc length: closed form in complex numbers in the plane,
        Umeyama's SVD in space."""
        z = arc_length_resample(prompt, self.points if points is None else points)
        return (_PlanarFits if z.shape[1] == 2 else _SpatialFits)(z)

    def _fit(self, xy, s, fits, ends, points: int | None = None):
        """Fit every segment from arc position ``starts`` to ``stops`` (``ends``) of the
        polyline ``xy`` (parametrised by ``s``), each resampled to ``points`` samples (default
        ``self.points``; the prompt in ``fits`` has as many), onto the prompt held by
        ``fits``; returns the relative residuals (C,)."""
        starts, stops = ends
        m = self.points if points is None else points
        u_arc = starts[:, None] + (stops - starts)[:, None] * np.linspace(0.0, 1.0, m)[None, :]
        return fits.fit(np.stack([np.interp(u_arc.ravel(), s, xy[:, j]).reshape(u_arc.shape)
                                  for j in range(xy.shape[1])], axis=-1))

    def _lengths(self, demo):
        s = arc_length(demo)
        lengths = np.arange(min(self.min_length, len(demo)), len(demo) + 1)
        return s, lengths[s[lengths - 1] > 0]

    def scores(self, demo: np.ndarray, prompt: np.ndarray):
        """Residual for every candidate prefix length; returns ``(lengths, residuals)``."""
        fits = self._prompt(prompt)
        s, lengths = self._lengths(demo)
        return lengths, self._fit(demo, s, fits, (np.zeros(len(lengths)), s[lengths - 1]))

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        return self.align_many([demo], prompt)[0]

    def align_many(self, demos: list[np.ndarray], prompt: np.ndarray) -> list[Alignment]:
        """Align ``prompt`` to each of ``demos`` in one batch (a skill library's classify).

        All demos are laid end to end on one arc-length axis, so a single interpolation serves
        every candidate of every demo. A candidate is a demo segment (start, length): starts
        at 0 only, unless ``segments`` — then any start, with ``start_weight`` × (start ÷ demo
        length) + ``start_penalty`` (for any start > 0) added to the objective: a prior for
        prompts that begin where the demo did. ``start_factor`` is a prior for ranking demos
        only (:attr:`Alignment.score`): a segment that starts after the demo's start counts
        its residual that many times, so another skill's segment must fit clearly better than
        a skill's own start to outrank it; the continuation still follows the segment that
        fits best.
        Coarse-to-fine: every ``stride``-th length (and every ``start_stride``-th start,
        default ``stride``), resampled to ``coarse_points``, then every one around the three
        best coarse candidates of each demo (the residual varies smoothly with both) — of
        each of the ``refine_top`` demos whose coarse best is best (default: all); every other
        demo keeps its coarse best, fitted once more at full resolution. With ``coarse_points``
        below ``points`` the refined candidates are ranked at coarse resolution too, and only
        each demo's 8 best are fitted at full resolution."""
        fits = self._prompt(prompt)
        coarse_fits = fits if self.coarse_points == self.points else self._prompt(
            prompt, self.coarse_points)
        k_prompt = len(prompt)
        parts, offset, xy, arcs = [], 0.0, [], []
        for d in demos:
            s, lengths = self._lengths(d)
            parts.append((offset, s, (len(d), self._paced(lengths, k_prompt))))
            xy.append(d)
            arcs.append(s + offset)
            offset += s[-1] + 1.0
        xy, arcs = np.concatenate(xy), np.concatenate(arcs)

        def fit(cands, fitter=fits, points=None):
            starts = np.concatenate([parts[i][0] + parts[i][1][c[:, 0]] for i, c in enumerate(cands)])
            stops = np.concatenate([parts[i][0] + parts[i][1][c.sum(1) - 1] for i, c in enumerate(cands)])
            c = np.concatenate(cands)
            res = residual = self._paced_fit(self._fit(xy, arcs, fitter, (starts, stops), points),
                                             c, k_prompt)
            if self.pace_weight:  # tempo prior: penalise segments far from the prompt's pace
                res = res + self._pace_penalty(c, k_prompt)
            if self.start_weight:
                n = np.concatenate([np.full(len(ci), len(parts[i][1])) for i, ci in enumerate(cands)])
                res = res + self.start_weight * c[:, 0] / n
            if self.start_penalty:  # a start of its own is one more degree of freedom
                res = res + self.start_penalty * (c[:, 0] > 0)
            if self.start_factor == 1.0:   # ranking = fitting: the same array, sorted once
                return res, res
            return res, res + (self.start_factor - 1.0) * residual * (c[:, 0] > 0)

        spaces = [space for _, _, space in parts]
        if self.stride > 1 or self.coarse_points != self.points:
            cands = self._coarse_to_fine(spaces, functools.partial(
                fit, fitter=coarse_fits, points=self.coarse_points), k_prompt)
        else:
            cands = [self._candidates(*space) for space in spaces]
        return self._alignments(cands, *fit(cands), fits, [len(p[1]) for p in parts],
                                path_length(prompt), k_prompt)

    def _coarse_to_fine(self, spaces: list, coarse_fit, k_prompt: int) -> list:
        """Per demo, the candidates left for the fit at full resolution (:meth:`align_many`):
        the coarse grid (pruned by the tempo prior for segments), refined around its best,
        and with ``coarse_points`` below ``points`` only the 8 best of those at coarse
        resolution. ``coarse_fit(cands) -> (res, ranked)`` fits at coarse resolution;
        ``spaces``: per demo (n, paced lengths)."""
        coarse = [self._coarse(*space) for space in spaces]
        if self.segments and self.pace_weight > 0:
            coarse, res, ranked = self._pruned(coarse, coarse_fit, k_prompt)
        else:
            res, ranked = coarse_fit(coarse)
        cands = self._refined(coarse, res, ranked, spaces)
        if self.coarse_points != self.points:   # the refined ones at coarse resolution
            cands = self._best_of(cands, *coarse_fit(cands), 8)
        return cands

    def _pace_penalty(self, cands: np.ndarray, k_prompt: int) -> np.ndarray:
        """The tempo prior's term (C,) of candidates (C, 2) (start, length) for a k-sample
        prompt: ``pace_weight`` × log(length ÷ k)², held at its value at ``pace_range``'s edge
        beyond it when ``tempo_range`` admits such lengths."""
        pace = np.log(cands[:, 1] / k_prompt) ** 2
        if self.tempo_range is not None:
            pace = np.minimum(pace, np.log(self.pace_range) ** 2)
        return self.pace_weight * pace

    def _paced_fit(self, residual: np.ndarray, cands: np.ndarray, k_prompt: int) -> np.ndarray:
        """Residuals (C,) of candidates (C, 2) as they count: ``tempo_factor`` times for a
        length outside ``pace_range`` that ``tempo_range`` admits."""
        if self.tempo_range is None:
            return residual
        outside = np.abs(np.log(cands[:, 1] / k_prompt)) > np.log(self.pace_range)
        return np.where(outside, self.tempo_factor * residual, residual)

    def _alignments(self, cands: list, res, ranked, fits, n_demos: list, length: float,
                    k_prompt: int) -> list[Alignment]:
        """Per demo, the :class:`Alignment` of its best-fitting candidate (lowest ``res``,
        all demos end to end), scored by its best-ranked one (lowest ``ranked``): the two
        differ only where ``start_factor`` makes the demo's own start outrank the segment
        that fits best."""
        out, k = [], 0
        for c, n_demo in zip(cands, n_demos):
            i = k + int(np.argmin(res[k:k + len(c)]))
            j = k + int(np.argmin(ranked[k:k + len(c)]))
            start, L = (int(v) for v in c[i - k])
            T = fits.similarity(i)
            residual = fits.mean_distance(i) / length
            out.append(Alignment(T, residual, L, {
                "objective": float(res[i]),
                "alignment": self.name, "matched_length": L, "matched_start": start,
                "scale": T.scale, **({"heading_demo": 0.0, "heading_prompt": T.angle}
                                     if T.dim == 2 else {})}, start,
                self._score(residual if j == i else fits.mean_distance(j) / length, c[j - k],
                            n_demo, k_prompt)))
            k += len(c)
        return out

    def _score(self, residual: float, candidate, n_demo: int, k_prompt: int) -> float:
        """A candidate (start, length)'s ranking score: its ``residual`` (mean distance ÷ the
        prompt's path length; × ``tempo_factor`` outside ``pace_range``, × ``start_factor``
        after the demo's start) plus the priors."""
        c = np.asarray(candidate, dtype=int).reshape(1, 2)
        start = int(c[0, 0])
        return (float(self._paced_fit(np.array([residual]), c, k_prompt)[0])
                * (self.start_factor if start else 1.0)
                + float(self._pace_penalty(c, k_prompt)[0])
                + self.start_weight * start / n_demo + self.start_penalty * (start > 0))

    def _starts(self, n: int) -> np.ndarray:
        return np.arange(n) if self.segments else np.zeros(1, int)

    @staticmethod
    def _grid(starts: np.ndarray, lengths: np.ndarray, n: int) -> np.ndarray:
        """(C, 2) (start, length) pairs of ``starts`` × ``lengths`` that fit in ``n`` samples,
        start-major (ascending starts, then lengths)."""
        grid = np.stack(np.meshgrid(starts, lengths, indexing="ij"), axis=-1).reshape(-1, 2)
        return grid[grid.sum(axis=1) <= n]

    def _candidates(self, n: int, lengths: np.ndarray) -> np.ndarray:
        """(C, 2) every candidate (start, length) pair on a demo of ``n`` samples."""
        return self._grid(self._starts(n), lengths, n)

    def _coarse(self, n: int, lengths: np.ndarray) -> np.ndarray:
        """Every ``stride``-th length (when there are more than 8 strides of them) and every
        ``start_stride``-th start (default ``stride``) of the candidates; all if that leaves
        none."""
        keep = lengths if len(lengths) <= 8 * self.stride else lengths[::self.stride]
        if not self.segments:   # prefixes: start 0 with each kept length (no grid to build)
            chosen = keep[keep <= n]
            if not len(chosen):
                chosen = lengths[lengths <= n]
            return np.column_stack([np.zeros(len(chosen), int), chosen])
        starts = self._starts(n)
        coarse = self._grid(starts[starts % (self.start_stride or self.stride) == 0], keep, n)
        return coarse if len(coarse) else self._candidates(n, lengths)

    def _pruned(self, coarse: list, fit, k_prompt: int):
        """The coarse candidates that can still be among their demo's three best (by fitting
        and by ranking objective), and both objectives, all demos end to end.

        Every objective is at least its candidate's tempo penalty. So the third of each demo's
        candidates nearest the prompt's pace is fitted first, and of the rest only those whose
        penalty is below both third-best objectives found, and every prefix (the refinement
        always keeps a demo's best prefix), are fitted at all. :meth:`_refined` sees the same
        three best of each demo; 38 % of the coarse candidates were never fitted (30 dev-half
        prompts against the 26 LASA skills, ``GeoGP("segments")``), and a 30-skill classify
        took 24–27 ms instead of 39–40 ms (/tmp script, 2-core Xeon)."""
        pens = [self._pace_penalty(c, k_prompt) for c in coarse]
        first = [p <= np.partition(p, len(p) // 3)[len(p) // 3] if len(p) else p > 0 for p in pens]
        res1, ranked1 = fit([c[m] for c, m in zip(coarse, first)])
        bounds = np.cumsum([0] + [int(m.sum()) for m in first])
        later = []
        for i, (c, p, m) in enumerate(zip(coarse, pens, first)):
            r, q = res1[bounds[i]:bounds[i + 1]], ranked1[bounds[i]:bounds[i + 1]]
            bar = max(np.partition(r, 2)[2], np.partition(q, 2)[2]) if len(r) >= 3 else np.inf
            later.append(~m & ((p <= bar) | (c[:, 0] == 0)))
        res2, ranked2 = fit([c[m] for c, m in zip(coarse, later)])
        kept, res, ranked, k1, k2 = [], [], [], 0, 0
        for c, m1, m2 in zip(coarse, first, later):   # both parts back in the demo's order
            keep = m1 | m2
            n1, n2 = int(m1.sum()), int(m2.sum())
            r, q = np.empty(len(c)), np.empty(len(c))
            r[m1], q[m1] = res1[k1:k1 + n1], ranked1[k1:k1 + n1]
            r[m2], q[m2] = res2[k2:k2 + n2], ranked2[k2:k2 + n2]
            k1, k2 = k1 + n1, k2 + n2
            kept.append(c[keep])
            res.append(r[keep])
            ranked.append(q[keep])
        res = np.concatenate(res)
        return kept, res, (res if ranked1 is res1 else np.concatenate(ranked))

    @staticmethod
    def _best_of(cands: list, res: np.ndarray, ranked: np.ndarray, keep: int) -> list:
        """Per demo, its ``keep`` candidates of lowest objective ``res`` and its ``keep`` of
        lowest ranking objective ``ranked`` (all demos end to end), in their original order."""
        out, k = [], 0
        for c in cands:
            r, q, k = res[k:k + len(c)], ranked[k:k + len(c)], k + len(c)
            best = np.argsort(r, kind="stable")[:keep]
            if ranked is not res:
                best = np.union1d(best, np.argsort(q, kind="stable")[:keep])
            out.append(c[np.sort(best)])
        return out

    def _around(self, start: int, length: int, n: int, lengths: np.ndarray) -> np.ndarray:
        """The candidates whose start is within the coarse start spacing ``ds`` of ``start``
        and whose end is within ``ds`` + ``stride`` of ``start + length``: both ends of the
        segment free to move as far as the coarse grid lies apart (segments only; prefixes are
        refined by one mask in :meth:`_refined`)."""
        ds = self.start_stride or self.stride
        starts = np.arange(max(start - ds, 0), min(start + ds, n - 1) + 1)
        reach = 2 * ds + self.stride
        grid = self._grid(starts, lengths[np.abs(lengths - length) <= reach], n)
        return grid[np.abs(grid.sum(axis=1) - (start + length)) <= ds + self.stride]

    def _refined(self, coarse: list, res: np.ndarray, ranked: np.ndarray, spaces: list) -> list:
        """Per demo, the candidates near (:meth:`_around`) its three best ``coarse`` ones,
        its three best-ranked ones where they differ (``start_factor``), and its best prefix
        when segments are searched, for the ``refine_top`` demos whose coarse best ranks
        best; every other demo keeps only its coarse best (and its best-ranked one).
        ``res``, ``ranked``: the coarse objectives and ranking objectives, all demos end to
        end; ``spaces``: per demo (n, paced lengths)."""
        bounds = np.cumsum([0] + [len(c) for c in coarse])
        bests = [float(ranked[bounds[i]:bounds[i + 1]].min()) for i in range(len(coarse))]
        top = set(np.argsort(bests)[: self.refine_top or len(coarse)].tolist())
        refined = []
        for i, (c, (n, lengths)) in enumerate(zip(coarse, spaces)):
            r, rank = res[bounds[i]:bounds[i + 1]], ranked[bounds[i]:bounds[i + 1]]
            if i not in top:                      # not a contender: its coarse best only
                refined.append(c[sorted({int(np.argmin(r)), int(np.argmin(rank))})])
                continue
            best = np.argsort(r)[:3]
            best = c[best if ranked is res else np.union1d(best, np.argsort(rank)[:3])]
            if not self.segments:   # prefixes: the lengths near the best, in one mask
                fit_in = lengths[lengths <= n]
                near = np.abs(fit_in[:, None] - best[None, :, 1]).min(axis=1) <= self.stride
                refined.append(np.column_stack([np.zeros(int(near.sum()), int), fit_in[near]]))
                continue
            prefix = c[:, 0] == 0
            if prefix.any():  # and the best prefix, always
                best = np.vstack([best, c[prefix][np.argmin(r[prefix])]])
            near = [self._around(int(b0), int(b1), n, lengths) for b0, b1 in best]
            refined.append(np.unique(np.concatenate(near), axis=0))
        return refined


ALIGNMENTS: dict[str, type[AlignmentStrategy]] = {}


def register_alignment(cls: type[AlignmentStrategy]) -> None:
    """Make ``cls`` buildable by its ``name`` in :func:`make_alignment` (and in configs)."""
    if not (isinstance(cls, type) and issubclass(cls, AlignmentStrategy)):
        raise ValueError(f"an alignment must subclass AlignmentStrategy, got {cls!r}")
    ALIGNMENTS[cls.name] = cls


register_alignment(PaperAlignment)
register_alignment(ProcrustesAlignment)


def make_alignment(spec) -> AlignmentStrategy:
    """Build an alignment strategy from a registered name (``"paper"``, ``"procrustes"``, …),
    ``{"name": ..., **params}``, or pass an :class:`AlignmentStrategy` through."""
    if isinstance(spec, AlignmentStrategy):
        return spec
    if isinstance(spec, str):
        spec = {"name": spec}
    if not isinstance(spec, dict) or "name" not in spec:
        raise ValueError(f"alignment must be a registered name ({sorted(ALIGNMENTS)}) or a dict "
                         f"with 'name', got {spec!r}")
    params = {k: v for k, v in spec.items() if k != "name"}
    if spec["name"] not in ALIGNMENTS:
        raise ValueError(f"unknown alignment {spec['name']!r}; known: {sorted(ALIGNMENTS)}")
    try:
        return ALIGNMENTS[spec["name"]](**params)
    except TypeError as exc:
        raise ValueError(f"bad parameters for alignment {spec['name']!r}: {exc}") from None


__all__ = ["Similarity", "rotation", "path_length", "arc_length", "arc_length_resample",
           "start_heading", "start_frame", "polar_features", "direction_features", "wrap_angle",
           "Alignment", "AlignmentStrategy", "PaperAlignment", "ProcrustesAlignment",
           "register_alignment", "make_alignment", "as_trajectory"]
