"""Drawings of several strokes in files: a CSV with a stroke column, read at the model's rate.

A drawing file is a CSV whose header is ``t,x,y,stroke`` (planar) or ``t,x,y,z,stroke`` (in
space), case- and space-insensitive: one row per sample, ``stroke`` an integer index (0-based,
or any increasing integers), the samples of a stroke contiguous and in time order. The pen is
up from one stroke's last sample to the next stroke's first: that time is the pen-up gap
(:attr:`p2a.drawing.Drawing.gaps`). A trajectory file (no stroke column, see
:func:`p2a.datasets.demos.load_trajectory`) is a one-stroke drawing.

Example:
    >>> import os, tempfile
    >>> from p2a.drawing import Drawing
    >>> bar = np.c_[np.linspace(0.0, 0.1, 11), np.zeros(11)]           # 0.5 s at 20 Hz
    >>> dot = np.array([[0.05, 0.03]])                                  # a tap
    >>> f = os.path.join(tempfile.mkdtemp(), "i.csv")
    >>> save_drawing(f, Drawing([bar, dot], gaps=[0.3]))
    >>> print(*open(f).read().splitlines()[-2:], sep="\\n")         # the dot, 0.3 s after the bar
    0.5,0.1,0.0,0
    0.8,0.05,0.03,1
    >>> load_drawing(f) == Drawing([bar, dot], gaps=[0.3])
    True
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from p2a.atomic import atomic_open
from p2a.datasets.demos import (
    DEFAULT_DT,
    TimestampWarning,
    clean_times,
    csv_rows,
    load_trajectory,
    read_csv,
    resample,
    time_scale,
    timing_advice,
)
from p2a.drawing import Drawing, as_drawing
from p2a.validation import positive

__all__ = ["DRAWING_HEADERS", "load_drawing", "save_drawing"]

DRAWING_HEADERS = (("t", "x", "y", "stroke"), ("t", "x", "y", "z", "stroke"))
"""The headers of a drawing file (planar, in space)."""

_TRAJECTORY_HEADERS = (("t", "x", "y"), ("t", "x", "y", "z"), ("x", "y"), ("x", "y", "z"))
_EXPECTED = ("'t,x,y,stroke' or 't,x,y,z,stroke' (or a trajectory's 't,x,y', 't,x,y,z', "
             "'x,y' or 'x,y,z': one stroke)")
#: Pen-up gaps are rounded to this many decimals of a second (a nanosecond): a CSV's times
#: carry 12 decimals, and their differences float noise below that.
_GAP_DECIMALS = 9
#: A stroke whose periods are all this close to 1/rate (seconds) is at the rate already.
_ON_GRID = 1e-9


# --------------------------------------------------------------------------- reading


def _stroke_runs(path: Path, index: np.ndarray, lines: np.ndarray) -> list[slice]:
    """The rows of each stroke, in file order; ``ValueError`` for a stroke index that is not
    an integer, runs back to an earlier stroke, or comes back after another stroke."""
    bad = np.flatnonzero(index != np.round(index))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"{path}:{lines[k]}: stroke must be an integer index, got {index[k]:g}")
    starts = np.flatnonzero(np.diff(index)) + 1
    for k in starts:
        if index[k] < index[k - 1]:
            seen = bool(np.any(index[:k] == index[k]))
            problem = (f"stroke {index[k]:g} comes back after stroke {index[k - 1]:g}: the samples "
                       "of a stroke must be contiguous" if seen else
                       f"stroke {index[k]:g} follows stroke {index[k - 1]:g}: stroke indices must increase")
            raise ValueError(f"{path}:{lines[k]}: {problem}")
    bounds = [0, *starts.tolist(), len(index)]
    return [slice(a, b) for a, b in zip(bounds, bounds[1:])]


def _read_rows(path: Path, time_unit: str):
    """A drawing file's times (s), positions and stroke indices, with their line numbers; None
    for a file without a stroke column (a trajectory)."""
    scale = time_scale(time_unit)
    if not path.is_file():
        raise ValueError(f"cannot read drawing file {path}: no such file")
    if path.suffix.lower() == ".npy":
        return None
    cols, values, lines = read_csv(path, DRAWING_HEADERS + _TRAJECTORY_HEADERS, expected=_EXPECTED,
                                   what="drawing")
    if cols[-1] != "stroke":
        return None
    if len(values) == 0:
        raise ValueError(f"{path}: no samples (a header and nothing else)")
    bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
    if bad.size:
        raise ValueError(f"{path}:{lines[bad[0]]}: NaN or inf in a sample")
    return values[:, 0] * scale, values[:, 1:-1], values[:, -1], lines


def _at_rate(pos: np.ndarray, t: np.ndarray, rate: float) -> np.ndarray:
    """One stroke's cleaned samples at ``rate``: as read when they are at the rate already, a
    single sample as it is, a stroke shorter than one period as its first and last samples."""
    periods = np.diff(t)
    if len(t) == 1 or np.all(np.abs(periods - 1.0 / rate) <= _ON_GRID):
        return pos
    if (t[-1] - t[0]) * rate < 1.0 - 1e-9:
        return pos[[0, -1]]
    return resample(pos, t, dt=1.0 / rate)


def _strokes(path: Path, rows, rate: float) -> Drawing:
    t, pos, index, lines = rows
    strokes, gaps, times, end = [], [], [], None
    for run in _stroke_runs(path, index, lines):
        k = f"stroke {index[run.start]:g}"
        if end is not None and t[run.start] < end:
            raise ValueError(f"{path}:{lines[run.start]}: {k} starts at t={t[run.start]:.6g} s, before "
                             f"the previous stroke ends (t={end:.6g} s): strokes must not overlap")
        p, s = clean_times(pos[run], t[run], source=f"{path}, {k}", stacklevel=3)
        if end is not None:
            gaps.append(round(float(s[0] - end), _GAP_DECIMALS))
        strokes.append(_at_rate(p, s, rate))
        times.append(s)
        end = float(s[-1])
    advice = timing_advice(np.concatenate(times), resampled=True)
    if advice is not None:
        warnings.warn(f"{path}: {advice}", TimestampWarning, stacklevel=3)
    return Drawing(strokes, gaps)


def load_drawing(path, rate: float = 20.0, time_unit: str = "s") -> Drawing:
    """Read a drawing file (module docstring), each stroke at ``rate`` samples per second.

    Each stroke is cleaned and resampled as :func:`~p2a.datasets.demos.load_trajectory` does
    with ``rate``: samples whose time repeats or runs back are dropped (a
    :class:`~p2a.datasets.demos.TimestampWarning` names the stroke), the rest linearly
    interpolated at ``t0 + k / rate``; a stroke at that rate already is kept sample for
    sample, a single sample (a dot, a tap) stays one sample, and a stroke shorter than one
    period its first and last. Times are in ``time_unit`` (``"s"`` or ``"ms"``). The pen-up gap
    after a stroke is the next one's first time minus its last, in seconds (to the
    nanosecond). A file without a stroke column (a trajectory: ``t,x,y``, ``t,x,y,z``, a
    ``.npy``) is one stroke, read by ``load_trajectory(path, rate=rate)``.

    Returns:
        a :class:`~p2a.drawing.Drawing` of ``(T_i, d)`` strokes, d = 2 or 3, in file order.

    Raises:
        ValueError: naming the file (and the line) for a missing, empty or unreadable file,
            a header without times, a value that is not a number, NaN/inf, a stroke index that
            is not an integer, decreasing or not contiguous, strokes that overlap in time, or
            a bad ``rate`` or ``time_unit``.

    >>> import os, tempfile
    >>> f = os.path.join(tempfile.mkdtemp(), "t.csv")
    >>> with open(f, "w") as fh:
    ...     _ = fh.write("t,x,y,stroke\\n0,0,0,0\\n0.1,0,2,0\\n0.3,-1,1,1\\n0.4,1,1,1\\n")
    >>> d = load_drawing(f)
    >>> [s.shape for s in d.strokes], d.gaps          # 20 Hz; the pen up from 0.1 s to 0.3 s
    ([(3, 2), (3, 2)], (0.2,))
    >>> d.strokes[0][:, 1]
    array([0., 1., 2.])
    """
    path = Path(path)
    rate = positive(rate, "rate")
    rows = _read_rows(path, time_unit)
    if rows is None:
        return Drawing([load_trajectory(path, rate=rate, time_unit=time_unit)])
    return _strokes(path, rows, rate)


# --------------------------------------------------------------------------- writing


def save_drawing(path, drawing, dt: float = DEFAULT_DT) -> None:
    """Write ``drawing`` (a :class:`~p2a.drawing.Drawing`, or one ``(T, d)`` stroke) as a
    drawing CSV, atomically (a reader never sees half a file, an old file survives an error).

    Stroke i's samples are ``dt`` apart; the first stroke starts at t = 0 and each next one
    its pen-up gap after the previous one's last sample (``dt`` where the gap is None).
    Positions are written exactly, so ``load_drawing(path, rate=1 / dt)`` gives the drawing
    back when its strokes are at that rate and its gaps known (to the nanosecond).

    >>> import os, tempfile
    >>> f = os.path.join(tempfile.mkdtemp(), "dots.csv")
    >>> save_drawing(f, Drawing([[[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.5]]]))
    >>> print(open(f).read().strip())
    t,x,y,z,stroke
    0.0,0.0,0.0,0.0,0
    0.05,1.0,0.0,0.5,1
    """
    drawing = as_drawing(drawing, "drawing")
    dt = positive(dt, "dt")
    path = Path(path)
    rows, start = [], 0.0
    for i, stroke in enumerate(drawing.strokes):
        t = start + dt * np.arange(len(stroke))
        rows += [f"{row},{i}" for row in csv_rows(t, stroke)]
        if i < len(drawing.gaps):
            gap = drawing.gaps[i]
            start = float(t[-1]) + (dt if gap is None else gap)
    header = ",".join(DRAWING_HEADERS[drawing.dim - 2])
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_open(path) as fh:
        fh.write(("\n".join([header, *rows]) + "\n").encode("ascii"))
