"""Input checks shared by the library boundary: every failure is a ``ValueError`` naming the problem."""

from __future__ import annotations

import numpy as np


def _real_dtype(arr: np.ndarray, name: str) -> None:
    """Refuse what NumPy would cast to float silently or with only a warning."""
    if arr.dtype.kind == "c":
        raise ValueError(f"{name} is complex ({arr.dtype}); positions must be real numbers")
    if arr.dtype.kind == "b":
        raise ValueError(f"{name} is boolean; positions must be real numbers")


#: The dimensions a trajectory may have: planar (whiteboard) and spatial.
DIMS = (2, 3)


def as_trajectory(points, name: str = "trajectory", min_len: int = 2,
                  dim: int | None = None) -> np.ndarray:
    """Return ``points`` as a float64 ``(T, d)`` array, d in :data:`DIMS` (``dim``: exactly
    that d), or raise ``ValueError``. A 2-D array is never lifted to 3-D or back.

    Accepts anything ``np.asarray`` understands, torch tensors included, and a one-stroke
    :class:`~p2a.drawing.Drawing` (its stroke); complex and boolean arrays are refused rather
    than cast, and a drawing of several strokes is refused naming its count.

    >>> as_trajectory([[0, 0], [1, 0]]).shape
    (2, 2)
    >>> as_trajectory([[0, 0, 0], [1, 0, 0]], "prompt", dim=2)
    Traceback (most recent call last):
    ...
    ValueError: prompt must have shape (T, 2), got (2, 3)
    >>> as_trajectory([[0j, 0], [1, 0]])
    Traceback (most recent call last):
    ...
    ValueError: trajectory is complex (complex128); positions must be real numbers
    """
    if hasattr(points, "strokes") and hasattr(points, "n_strokes"):   # a p2a.Drawing
        if points.n_strokes != 1:
            raise ValueError(f"{name} is a drawing of {points.n_strokes} strokes; this takes one "
                             f"stroke {_shape_text(dim)} (GeoGP and its SkillLibrary take drawings)")
        points = points.strokes[0]
    if hasattr(points, "detach"):  # torch.Tensor
        points = points.detach().cpu().numpy()
    try:
        raw = np.asarray(points)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric {_shape_text(dim)} array: {exc}") from None
    _real_dtype(raw, name)
    if raw.dtype == object:
        for v in raw.flat:
            if isinstance(v, (bool, np.bool_, complex, np.complexfloating)):
                raise ValueError(f"{name} holds a {type(v).__name__} value ({v!r}); "
                                 "positions must be real numbers")
    try:
        arr = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric {_shape_text(dim)} array: {exc}") from None
    if arr.ndim != 2 or arr.shape[1] not in ((dim,) if dim is not None else DIMS):
        raise ValueError(f"{name} must have shape {_shape_text(dim)}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    if len(arr) < min_len:
        raise ValueError(f"{name} has {counted(len(arr), 'sample')}, at least {min_len} are needed")
    return arr


def _shape_text(dim: int | None) -> str:
    return f"(T, {dim})" if dim is not None else " or ".join(f"(T, {d})" for d in DIMS)


def require_moving(points: np.ndarray, name: str = "prompt", rel_tol: float = 1e-9) -> float:
    """Return the path length of ``points``; raise if the path does not move."""
    length = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    scale = max(1.0, float(np.abs(points).max()))
    if not np.isfinite(length) or length <= rel_tol * scale:
        raise ValueError(f"{name} does not move (path length {length:.3g})")
    return length


def positive(value, name: str) -> float:
    """Return ``value`` as a float after checking that it is finite and > 0 (a bool or a
    complex number is not a positive number)."""
    if isinstance(value, (bool, np.bool_, complex, np.complexfloating)):
        raise ValueError(f"{name} must be a positive number, got {plain_number(value)!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number, got {plain_number(value)!r}") from None
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a positive number, got {plain_number(value)!r}")
    return v


def positive_int(value, name: str, minimum: int = 1) -> int:
    """Return ``value`` as an int after checking that it is an integer >= ``minimum``."""
    try:
        ok = not isinstance(value, bool) and float(value).is_integer()
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {plain_number(value)!r}")
    v = int(value)
    if v < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {plain_number(value)!r}")
    return v


def plain_number(value):
    """A NumPy scalar as the Python number it holds (so a message says ``-1.0``, not
    ``np.float64(-1.0)``); anything else as it is."""
    return value.item() if isinstance(value, np.generic) else value


def counted(n: int, noun: str) -> str:
    """``"1 sample"``, ``"3 samples"``."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"
