"""Arc length, start frames and direction features of a (T, d) path.
"""

from __future__ import annotations

import numpy as np

from p2a.geometry.similarity import rotation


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
    in the axes of ``frame`` (d, d) (:func:`p2a.geometry.paths.start_frame`). In the plane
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


__all__ = ["path_length", "arc_length", "arc_length_resample", "start_heading", "start_frame",
           "polar_features", "direction_features", "wrap_angle"]
