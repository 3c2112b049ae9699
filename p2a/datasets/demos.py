"""Trajectory I/O, resampling to a fixed rate, and the bundled demonstrations.

A trajectory is a float64 array ``(T, 2)`` of planar positions, or ``(T, 3)`` of positions in
space, sampled at a fixed period ``dt`` (default 0.05 s, 20 Hz). Units are free: the bundled
demonstrations are in metres, a user's data may be in millimetres, pixels or any unit (GeoGP
is invariant to scale; a pen speed is then in that unit per second). Times are seconds.
Files are CSV whose header names the columns, ``t,x,y`` or ``t,x,y,z`` (``x,y`` and
``x,y,z``, without times, are also read), or ``.npy`` holding ``[x, y]`` ``(T, 2)``,
``[t, x, y]`` ``(T, 3)`` or ``[t, x, y, z]`` ``(T, 4)``: a ``.npy`` of three columns is always
planar with times, so 3-D positions go in a ``.npy`` with their times (as
:func:`save_trajectory` writes them) or in a CSV.

A recording as a tablet or a tracker gives it (irregular timestamps, the odd repeated or
backward one) loads at a fixed rate with ``load_trajectory(path, rate=20)``; timestamps in
milliseconds with ``time_unit="ms"``. Raw arrays go through :func:`resample`.

Choosing the rate:
    The model expects samples at one fixed rate (20 Hz, ``dt = 0.05 s``, by default, as the
    bundled demonstrations are). A stroke drawn fast gives few samples at 20 Hz: a 1.6 s
    stroke is 33 samples, and a prompt of a fifth of it only 7. For strokes of a second or
    two use a higher rate, e.g. ``rate=50`` (``dt = 0.02``), and use the *same* rate for the
    demonstration and for every prompt: a skill's pace is counted in samples, so a prompt at
    another rate looks like the skill drawn at another speed.

The bundled demonstrations live in ``<repo>/data/demos`` (made by ``data/make_demos.py``);
they are drawn on a 20 cm board centred at the origin, so every coordinate lies in
``[-0.1, 0.1]`` m.

Example:
    >>> from p2a.datasets.demos import load_demo, resample
    >>> demo = load_demo("alpha")            # (T, 2), dt = 0.05 s
    >>> demo.shape[1]
    2
    >>> line = resample([[0.0, 0.0], [0.1, 0.0]], pen_speed=0.04)   # 2 mm apart
    >>> line.shape
    (51, 2)
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from p2a.atomic import atomic_open
from p2a.validation import as_trajectory, counted, plain_number, positive

__all__ = [
    "DEFAULT_DT",
    "DEMO_DIR",
    "BOARD_SIZE",
    "TIME_UNITS",
    "TimestampWarning",
    "read_csv",
    "time_scale",
    "clean_times",
    "timing_advice",
    "csv_rows",
    "load_trajectory",
    "save_trajectory",
    "resample",
    "load_demo",
    "demo_names",
]

DEFAULT_DT = 0.05
"""Default sampling period in seconds (20 Hz)."""

BOARD_SIZE = 0.2
"""Side of the square board the bundled demos are drawn on, metres (centred at the origin)."""

TIME_UNITS = {"s": 1.0, "ms": 1e-3}
"""The units a file's ``t`` column may be in (``time_unit=``), and their length in seconds."""

_HERE = Path(__file__).resolve().parents[1]   # the p2a package
DEMO_DIR = next((d for d in (_HERE / "_demos", _HERE.parent / "data" / "demos") if d.is_dir()),
                _HERE.parent / "data" / "demos")
"""Folder of the bundled demonstrations: ``<repo>/data/demos`` in a source checkout, the
wheel's ``p2a/_demos`` (the same files, see pyproject.toml) in a regular install.

:meta hide-value:
"""

#: Times whose longest period exceeds the shortest by this factor are called irregular.
_IRREGULAR_RATIO = 1.5
#: A median period (s) or a span (s) above these is implausible for a stroke timed in seconds.
_MAX_PERIOD_S, _MAX_SPAN_S = 1.0, 600.0


class TimestampWarning(UserWarning):
    """A file's timestamps were cleaned, or look irregular or not in seconds (the message
    says what was done, or what to pass)."""


# --------------------------------------------------------------------------- validation


def _as_times(times, n: int) -> np.ndarray:
    """``times`` as a finite float64 ``(n,)`` array (not necessarily increasing)."""
    if hasattr(times, "detach"):
        times = times.detach().cpu().numpy()
    try:
        t = np.asarray(times, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"times must be a numeric 1-D array: {exc}") from None
    if t.ndim != 1 or t.shape[0] != n:
        raise ValueError(f"times must have shape ({n},) to match points, got {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("times contains NaN or inf")
    return t


def _check_times(times, n: int) -> np.ndarray:
    t = _as_times(times, n)
    if np.any(np.diff(t) <= 0.0):
        k = int(np.argmax(np.diff(t) <= 0.0))
        raise ValueError(
            f"times must be strictly increasing (times[{k}]={float(t[k])!r}, "
            f"times[{k + 1}]={float(t[k + 1])!r})"
        )
    return t


# --------------------------------------------------------------------------- resampling


def _interp(tq: np.ndarray, t: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Every column of ``pts`` (sampled at ``t``) linearly interpolated at ``tq``."""
    return np.column_stack([np.interp(tq, t, pts[:, j]) for j in range(pts.shape[1])])


def _time_grid(t: np.ndarray, dt: float) -> np.ndarray:
    """``t[0] + k*dt`` for every k with that time not after ``t[-1]`` (at least 2 of them)."""
    n = int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1
    if n < 2:
        raise ValueError(
            f"duration {t[-1] - t[0]:.4g} s is shorter than dt={dt:g} s: fewer than 2 samples"
        )
    tq = t[0] + dt * np.arange(n)
    tq[-1] = min(tq[-1], t[-1])
    return tq


def resample(points, times=None, *, pen_speed=None, dt: float = DEFAULT_DT) -> np.ndarray:
    """Resample raw input, planar or in space, to a trajectory with a fixed period ``dt``.

    Give exactly one of:

    * ``times`` ``(N,)``, strictly increasing seconds: the samples are linearly interpolated at
      ``times[0] + k*dt`` for every ``k`` with that time not after ``times[-1]``.
    * ``pen_speed`` (position units per second, e.g. m/s): ``points`` is a drawn polyline;
      the result walks along it by arc length so that consecutive samples are
      ``pen_speed*dt`` apart. The polyline's end point is kept (the last step may be shorter).

    Args:
        points: ``(N, 2)`` or ``(N, 3)`` positions, N >= 2, any unit.
        times: ``(N,)`` sample times in seconds, or None.
        pen_speed: pen speed in position units per second, or None.
        dt: output period in seconds, > 0 (``1 / rate``).

    Returns:
        ``(T, 2)`` or ``(T, 3)`` (as ``points``) float64 array, T >= 2.

    Example:
        >>> import numpy as np
        >>> resample([[0, 0], [1, 0]], times=[0.0, 1.0], dt=0.25)[:, 0]
        array([0.  , 0.25, 0.5 , 0.75, 1.  ])
        >>> p = resample([[0, 0], [0.01, 0], [0.01, 0.01]], pen_speed=0.02, dt=0.05)
        >>> p.shape, float(np.linalg.norm(p[1] - p[0]))
        ((21, 2), 0.001)
        >>> resample([[0, 0, 0], [0, 0, 2]], times=[0.0, 0.1], dt=0.05)[:, 2]
        array([0., 1., 2.])
    """
    if (times is None) == (pen_speed is None):
        raise ValueError("give exactly one of times or pen_speed (got both or neither)")
    pts = as_trajectory(points, "points", min_len=2)
    dt = positive(dt, "dt")
    if times is not None:
        t = _check_times(times, pts.shape[0])
        return _interp(_time_grid(t, dt), t, pts)

    step = positive(pen_speed, "pen_speed") * dt
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    keep = np.concatenate([[True], seg > 0.0])  # drop repeated points
    pts, seg = pts[keep], seg[seg > 0.0]
    if pts.shape[0] < 2:
        raise ValueError("points do not move (zero path length)")
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1]
    sq = step * np.arange(int(np.floor(total / step + 1e-9)) + 1)
    if total - sq[-1] > 1e-9 * step:
        sq = np.append(sq, total)
    else:
        sq[-1] = total
    if sq.shape[0] < 2:  # path shorter than one step: start and end
        sq = np.array([0.0, total])
    return _interp(sq, s, pts)


# --------------------------------------------------------------------------- timestamps


def time_scale(time_unit) -> float:
    """Seconds per unit of ``time_unit`` (one of :data:`TIME_UNITS`), or ``ValueError``.

    >>> time_scale("ms")
    0.001
    """
    if not isinstance(time_unit, str) or time_unit not in TIME_UNITS:
        allowed = " or ".join(repr(u) for u in TIME_UNITS)
        raise ValueError(f"time_unit must be {allowed} (seconds or milliseconds), got "
                         f"{plain_number(time_unit)!r}; convert other units to seconds first")
    return TIME_UNITS[time_unit]


def _clean_times(t: np.ndarray) -> tuple[np.ndarray, int, int]:
    """The samples to keep (a mask) and how many were dropped because their time repeats
    the previous kept time, or runs back before it."""
    before = np.maximum.accumulate(t)[:-1]   # the last kept time before each sample
    keep = np.concatenate([[True], t[1:] > before])
    repeated, backwards = int(np.sum(t[1:] == before)), int(np.sum(t[1:] < before))
    return keep, repeated, backwards


def _dropped_text(path, repeated: int, backwards: int, n: int) -> str:
    parts = [f"{repeated} repeated the previous time"] if repeated else []
    parts += [f"{backwards} ran backwards"] if backwards else []
    return (f"{path}: dropped {repeated + backwards} of {counted(n, 'sample')} whose time did not increase "
            f"({', '.join(parts)})")


def timing_advice(t: np.ndarray, resampled: bool) -> str | None:
    """What is odd about times ``t`` ``(N,)`` (seconds, increasing), and what to pass; None if
    nothing. Times that do not look like seconds are odd; uneven periods are odd only when the
    samples are not ``resampled`` to a fixed rate.

    >>> timing_advice(np.array([0.0, 10.0, 20.0]), resampled=True)[:38]
    'the t column does not look like second'
    >>> timing_advice(np.array([0.0, 0.01, 0.05]), resampled=True) is None
    True
    """
    if len(t) < 2:
        return None
    periods = np.diff(t)
    median, span = float(np.median(periods)), float(t[-1] - t[0])
    if median > _MAX_PERIOD_S or span > _MAX_SPAN_S:
        return (f"the t column does not look like seconds (median period {median:.4g}, span "
                f"{span:.4g}): if it is in milliseconds, pass time_unit=\"ms\"")
    if resampled:
        return None
    ratio = float(periods.max() / periods.min())
    if ratio > _IRREGULAR_RATIO:
        return (f"the samples are unevenly spaced in time (periods {periods.min():.3g} to "
                f"{periods.max():.3g} s) and are returned as read: pass rate= (e.g. rate=20) "
                "to resample them to a fixed rate")
    return None


def clean_times(pos: np.ndarray, t: np.ndarray, *, source, stacklevel: int = 2
                ) -> tuple[np.ndarray, np.ndarray]:
    """Samples ``pos`` ``(N, d)`` at times ``t`` ``(N,)`` without those whose time repeats the
    previous kept time or runs back before it: a :class:`TimestampWarning` (its message starts
    with ``source``, a file's name, say) counts them. The first sample is always kept, so the
    kept times rise strictly. ``stacklevel`` as for :func:`warnings.warn`.

    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as notes:
    ...     warnings.simplefilter("always")
    ...     pos, t = clean_times(np.arange(8.0).reshape(4, 2), np.array([0, 1, 1, 2.0]), source="pen.csv")
    >>> t
    array([0., 1., 2.])
    >>> print(notes[0].message)
    pen.csv: dropped 1 of 4 samples whose time did not increase (1 repeated the previous time)
    """
    keep, repeated, backwards = _clean_times(t)
    if repeated or backwards:
        warnings.warn(_dropped_text(source, repeated, backwards, len(t)), TimestampWarning,
                      stacklevel=stacklevel + 1)
    return pos[keep], t[keep]


def _cleaned(path: Path, pos: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A file's samples without those whose time does not increase (a warning counts them)."""
    pos, t = clean_times(pos, t, source=path, stacklevel=3)
    if len(t) < 2:
        raise ValueError(f"{path}: {counted(len(t), 'sample')} left once times that do not increase "
                         "are dropped, at least 2 are needed")
    return pos, t


def _at_rate(path: Path, pos: np.ndarray, t: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples at increasing times ``t`` linearly interpolated at ``rate``: positions, times."""
    try:
        tq = _time_grid(t, 1.0 / rate)
    except ValueError:
        raise ValueError(f"{path}: the stroke lasts {t[-1] - t[0]:.4g} s, less than one period "
                         f"at rate={rate:g} (1/{rate:g} s): fewer than 2 samples") from None
    return _interp(tq, t, pos), tq


# --------------------------------------------------------------------------- file I/O


def read_csv(path, headers, *, expected: str, what: str = "trajectory"
             ) -> tuple[list[str], np.ndarray, np.ndarray]:
    """A CSV file's columns, its values ``(N, k)`` float64 and each row's line number ``(N,)``.

    The header (case- and space-insensitive) must be one of ``headers`` (lists of column
    names); blank lines are skipped. ``ValueError`` names the file (and the line) for a file
    that cannot be read (``what`` names its kind), an empty file, a header not in ``headers``
    (the message says it must be ``expected``), a row of the wrong length or a value that is
    not a number. NaN and inf are read as they are.

    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "a.csv")
    >>> with open(f, "w") as fh:
    ...     _ = fh.write("T, X\\n0,1\\n\\n1,2\\n")
    >>> cols, values, lines = read_csv(f, [["t", "x"]], expected="'t,x'")
    >>> cols, values.tolist(), lines.tolist()
    (['t', 'x'], [[0.0, 1.0], [1.0, 2.0]], [2, 4])
    """
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline()
            body = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read {what} file {path}: {exc}") from None
    if not header.strip() and not body.strip():
        raise ValueError(f"{path}: the file is empty (no header line, no samples)")
    cols = [c.strip().lower() for c in header.strip().split(",")]
    if cols not in [list(h) for h in headers]:
        raise ValueError(f"{path}: header must be {expected}, got {header.strip()!r}")
    rows, lines = [], []
    for lineno, line in enumerate(body.splitlines(), start=2):
        if not line.strip():
            continue
        parts = line.split(",")
        if len(parts) != len(cols):
            raise ValueError(f"{path}:{lineno}: expected {len(cols)} values, got {len(parts)}")
        try:
            rows.append([float(p) for p in parts])
        except ValueError:
            raise ValueError(f"{path}:{lineno}: not a number in {line.strip()!r}") from None
        lines.append(lineno)
    return cols, np.array(rows, dtype=np.float64).reshape(-1, len(cols)), np.array(lines, dtype=int)


def _read_csv(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    cols, data, _ = read_csv(path, _CSV_HEADERS, expected="'t,x,y' or 't,x,y,z' (or 'x,y' or "
                             "'x,y,z', without times)")
    if cols[0] == "t":
        return data[:, 1:], data[:, 0]
    return data, None


_CSV_HEADERS = (["t", "x", "y"], ["t", "x", "y", "z"], ["x", "y"], ["x", "y", "z"])


def _read_npy(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise ValueError(f"cannot read trajectory file {path}: {exc}") from None
    if not isinstance(data, np.ndarray) or data.ndim != 2 or data.shape[1] not in (2, 3, 4):
        shape = getattr(data, "shape", None)
        raise ValueError(f"{path}: array must have shape (T, 2) [x, y], (T, 3) [t, x, y] or "
                         f"(T, 4) [t, x, y, z], got {shape}")
    try:
        data = data.astype(np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{path}: array is not numeric (dtype {data.dtype})") from None
    if data.shape[1] > 2:
        return data[:, 1:], data[:, 0]
    return data, None


def _read(path: Path, time_unit) -> tuple[np.ndarray, np.ndarray | None]:
    """A file's positions and its times in seconds (finite, not yet checked for order)."""
    scale = time_scale(time_unit)
    if not path.is_file():
        raise ValueError(f"cannot read trajectory file {path}: no such file")
    pos, t = _read_npy(path) if path.suffix.lower() == ".npy" else _read_csv(path)
    pos = as_trajectory(pos, f"trajectory in {path}", min_len=2)
    if t is None:
        return pos, None
    try:
        return pos, _as_times(t, pos.shape[0]) * scale
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def load_trajectory(path, *, rate=None, time_unit: str = "s", return_times: bool = False):
    """Read a 2-D or 3-D trajectory file, as recorded (default) or resampled to ``rate``.

    A CSV's header says what it holds: ``t,x,y`` / ``x,y`` (planar) or ``t,x,y,z`` / ``x,y,z``
    (3-D; case- and space-insensitive); a ``.npy`` holds ``[x, y]``, ``[t, x, y]`` or
    ``[t, x, y, z]`` columns. Positions in any unit; times in ``time_unit`` (``"s"``, or
    ``"ms"``, converted to seconds).

    With ``rate`` (samples per second, e.g. 20) the file must have times: samples whose time
    repeats the previous kept one, or runs back before it, are dropped with a
    :class:`TimestampWarning` that counts them, and the rest are linearly interpolated at
    ``t0 + k / rate``: a stroke of ``D`` seconds gives ``floor(D * rate) + 1`` samples. Use the
    same rate for a demonstration and its prompts (*Choosing the rate*, in the module doc).
    Without ``rate`` the samples come as read (a ``t`` column must be strictly increasing),
    with a :class:`TimestampWarning` if their spacing is irregular. Either way, times that do
    not look like seconds (a median period over 1 s, a span over 10 minutes) warn to pass
    ``time_unit="ms"``.

    Returns ``(T, d)`` float64 positions, or ``(positions, times)`` with ``return_times``
    (seconds; None for a file without times; with ``rate``, the resampled times).
    ``ValueError`` names the file (and the CSV line) for a missing, malformed or badly shaped
    file, NaN/inf, fewer than 2 points, non-increasing times without ``rate``, ``rate``
    without times, or a bad ``rate`` or ``time_unit``.

    >>> import tempfile, os
    >>> h = os.path.join(tempfile.mkdtemp(), "pen_ms.csv")          # milliseconds, uneven
    >>> with open(h, "w") as fh:
    ...     _ = fh.write("t,x,y\\n0,0,0\\n7,7,0\\n20,20,0\\n31,31,0\\n40,40,0\\n")
    >>> pos, t = load_trajectory(h, rate=100, time_unit="ms", return_times=True)
    >>> pos[:, 0], t
    (array([ 0., 10., 20., 30., 40.]), array([0.  , 0.01, 0.02, 0.03, 0.04]))
    """
    path = Path(path)
    pos, t = _read(path, time_unit)
    if rate is not None:
        rate = positive(rate, "rate")
        if t is None:
            raise ValueError(f"{path} has no t column, so there is no time to resample by at "
                             f"rate={rate:g}: load it without rate and use "
                             "resample(points, pen_speed=...) to walk along it at a pen speed")
    if t is None:
        return (pos, None) if return_times else pos
    if rate is not None:
        pos, t = _cleaned(path, pos, t)
    else:
        try:
            t = _check_times(t, pos.shape[0])
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}; pass rate= to drop such samples and resample "
                             "the rest") from None
    advice = timing_advice(t, resampled=rate is not None)
    if advice is not None:
        warnings.warn(f"{path}: {advice}", TimestampWarning, stacklevel=2)
    if rate is not None:
        pos, t = _at_rate(path, pos, t, rate)
    return (pos, t) if return_times else pos


def csv_rows(t: np.ndarray, pos: np.ndarray, decimals: int | None = None) -> list[str]:
    """CSV lines ``t,x,y[,z]`` for times ``t`` ``(T,)`` and positions ``pos`` ``(T, d)``: by
    default times as their shortest repr after rounding to 12 decimals (``0.05``, not
    ``0.05000000000000000277``) and positions as their shortest exact repr; with ``decimals``,
    every value with that many digits after the point.

    >>> csv_rows(np.array([0.0, 0.1 + 0.2]), np.array([[1.0, 2.0], [0.5, 1 / 3]]))
    ['0.0,1.0,2.0', '0.3,0.5,0.3333333333333333']
    """
    if decimals is not None:
        fmt = f"%.{int(decimals)}f"
        return [",".join(fmt % v for v in row) for row in np.column_stack([t, pos])]
    times = [repr(float(v)) for v in np.round(t, 12)]
    return [",".join([k, *(repr(float(v)) for v in row)]) for k, row in zip(times, pos)]


def save_trajectory(path, positions, dt: float = DEFAULT_DT, *, decimals: int | None = None):
    """Write ``positions`` ``(T, 2)`` or ``(T, 3)`` with times ``k*dt``, atomically.

    The suffix picks the format: ``.npy`` stores a ``(T, 3)`` ``[t, x, y]`` or ``(T, 4)``
    ``[t, x, y, z]`` array, anything else a CSV with header ``t,x,y`` or ``t,x,y,z``. The file
    is written to a temporary file in the same folder and moved into place, so a reader never
    sees half a file. :func:`load_trajectory` reads the positions back exactly; a CSV's times
    are ``k*dt`` rounded to 12 decimals, so they read as ``0.05``, ``0.1``, ``0.15``.

    Args:
        path: destination.
        positions: ``(T, 2)`` or ``(T, 3)`` array-like, T >= 2, finite.
        dt: sampling period in seconds, > 0.
        decimals: CSV only; digits after the decimal point (default: exact round trip).

    Example:
        >>> import tempfile, os
        >>> f = os.path.join(tempfile.mkdtemp(), "demo.npy")
        >>> save_trajectory(f, [[0.0, 0.0], [0.01, 0.02]], dt=0.1)
        >>> load_trajectory(f, return_times=True)[1]
        array([0. , 0.1])
        >>> g = os.path.join(tempfile.mkdtemp(), "reach.csv")
        >>> save_trajectory(g, [[0.0, 0.0, 0.0], [0.01, 0.0, 0.02]], decimals=2)
        >>> print(open(g).read().strip())
        t,x,y,z
        0.00,0.00,0.00,0.00
        0.05,0.01,0.00,0.02
        >>> save_trajectory(g, [[0.0, 0.0], [0.1, 0.2], [0.3, 0.4], [0.6, 0.8]])
        >>> print(open(g).read().strip())
        t,x,y
        0.0,0.0,0.0
        0.05,0.1,0.2
        0.1,0.3,0.4
        0.15,0.6,0.8
    """
    pos = as_trajectory(positions, "positions", min_len=2)
    dt = positive(dt, "dt")
    path = Path(path)
    t = dt * np.arange(pos.shape[0])
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_open(path) as fh:
        if path.suffix.lower() == ".npy":
            np.save(fh, np.column_stack([t, pos]), allow_pickle=False)
        else:
            header = "t,x,y" if pos.shape[1] == 2 else "t,x,y,z"
            fh.write(("\n".join([header, *csv_rows(t, pos, decimals)]) + "\n").encode("ascii"))


# --------------------------------------------------------------------------- bundled demos


def _demo_dir() -> Path:
    if not DEMO_DIR.is_dir():
        raise FileNotFoundError(
            f"bundled demos not found at {DEMO_DIR}: the install lacks p2a/_demos and this is "
            "not a source checkout with data/demos"
        )
    return DEMO_DIR


def demo_names() -> list[str]:
    """Names of the bundled demonstrations, sorted.

    Example:
        >>> "treble_clef" in demo_names()
        True
    """
    return sorted(p.stem for p in _demo_dir().glob("*.csv"))


def load_demo(name: str) -> np.ndarray:
    """Load a bundled demonstration as a ``(T, 2)`` float64 array (metres, dt = 0.05 s).

    Raises:
        ValueError: unknown name (the message lists the known ones).

    Example:
        >>> demo = load_demo("spiral")
        >>> 150 <= len(demo) <= 400
        True
    """
    names = demo_names()
    if name not in names:
        raise ValueError(f"unknown demo {name!r}; known demos: {', '.join(names)}")
    return load_trajectory(_demo_dir() / f"{name}.csv")
