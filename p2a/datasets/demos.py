"""Trajectory I/O, resampling to a fixed rate, and the bundled demonstrations.

A trajectory is a float64 array ``(T, 2)`` of planar positions, or ``(T, 3)`` of positions in
space, in metres, sampled at a fixed period ``dt`` (default 0.05 s, 20 Hz). Files are CSV
whose header names the columns, ``t,x,y`` or ``t,x,y,z`` (``x,y`` and ``x,y,z``, without
times, are also read), or ``.npy`` holding ``[x, y]`` ``(T, 2)``, ``[t, x, y]`` ``(T, 3)`` or
``[t, x, y, z]`` ``(T, 4)``: a ``.npy`` of three columns is always planar with times, so
3-D positions go in a ``.npy`` with their times (as :func:`save_trajectory` writes them) or
in a CSV.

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

from pathlib import Path

import numpy as np

from p2a.atomic import atomic_open
from p2a.validation import as_trajectory, positive

__all__ = [
    "DEFAULT_DT",
    "DEMO_DIR",
    "BOARD_SIZE",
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

_HERE = Path(__file__).resolve().parents[1]   # the p2a package
DEMO_DIR = next((d for d in (_HERE / "_demos", _HERE.parent / "data" / "demos") if d.is_dir()),
                _HERE.parent / "data" / "demos")
"""Folder of the bundled demonstrations: ``<repo>/data/demos`` in a source checkout, the
wheel's ``p2a/_demos`` (the same files, see pyproject.toml) in a regular install."""


# --------------------------------------------------------------------------- validation


def _check_times(times, n: int) -> np.ndarray:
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
    if np.any(np.diff(t) <= 0.0):
        k = int(np.argmax(np.diff(t) <= 0.0))
        raise ValueError(
            f"times must be strictly increasing (times[{k}]={t[k]!r}, times[{k + 1}]={t[k + 1]!r})"
        )
    return t


# --------------------------------------------------------------------------- resampling


def resample(points, times=None, *, pen_speed=None, dt: float = DEFAULT_DT) -> np.ndarray:
    """Resample raw input to a trajectory with a fixed period ``dt``.

    Give exactly one of:

    * ``times`` ``(N,)``, strictly increasing seconds: the samples are linearly interpolated at
      ``times[0] + k*dt`` for every ``k`` with that time not after ``times[-1]``.
    * ``pen_speed`` (m/s): ``points`` is a drawn polyline; the result walks along it by arc
      length so that consecutive samples are ``pen_speed*dt`` apart. The polyline's end point
      is kept (the last step may be shorter).

    Args:
        points: ``(N, 2)`` positions, N >= 2.
        times: ``(N,)`` sample times, or None.
        pen_speed: pen speed in m/s, or None.
        dt: output period in seconds, > 0.

    Returns:
        ``(T, 2)`` float64 array, T >= 2.

    Example:
        >>> import numpy as np
        >>> resample([[0, 0], [1, 0]], times=[0.0, 1.0], dt=0.25)[:, 0]
        array([0.  , 0.25, 0.5 , 0.75, 1.  ])
        >>> p = resample([[0, 0], [0.01, 0], [0.01, 0.01]], pen_speed=0.02, dt=0.05)
        >>> p.shape, float(np.linalg.norm(p[1] - p[0]))
        ((21, 2), 0.001)
    """
    if (times is None) == (pen_speed is None):
        raise ValueError("give exactly one of times or pen_speed (got both or neither)")
    pts = as_trajectory(points, "points", dim=2)
    dt = positive(dt, "dt")
    if times is not None:
        t = _check_times(times, pts.shape[0])
        n = int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1
        if n < 2:
            raise ValueError(
                f"duration {t[-1] - t[0]:.4g} s is shorter than dt={dt:g} s: fewer than 2 samples"
            )
        tq = t[0] + dt * np.arange(n)
        tq[-1] = min(tq[-1], t[-1])
        return np.column_stack([np.interp(tq, t, pts[:, 0]), np.interp(tq, t, pts[:, 1])])

    speed = positive(pen_speed, "pen_speed")
    step = speed * dt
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
    return np.column_stack([np.interp(sq, s, pts[:, 0]), np.interp(sq, s, pts[:, 1])])


# --------------------------------------------------------------------------- file I/O


def _read_csv(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline()
            body = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read trajectory file {path}: {exc}") from None
    cols = [c.strip().lower() for c in header.strip().split(",")]
    if cols not in _CSV_HEADERS:
        raise ValueError(f"{path}: header must be 't,x,y' or 't,x,y,z' (or 'x,y' or 'x,y,z', "
                         f"without times), got {header.strip()!r}")
    has_t = cols[0] == "t"
    rows = []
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
    data = np.array(rows, dtype=np.float64).reshape(-1, len(cols))
    if has_t:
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


def load_trajectory(path, *, return_times: bool = False):
    """Read a 2-D or 3-D trajectory file.

    A CSV's header says what it holds: ``t,x,y`` or ``x,y`` is planar, ``t,x,y,z`` or
    ``x,y,z`` is 3-D (names are case- and space-insensitive). A ``.npy`` holds ``[x, y]``
    ``(T, 2)``, ``[t, x, y]`` ``(T, 3)`` or ``[t, x, y, z]`` ``(T, 4)``.

    Args:
        path: file path; ``.npy`` is read as NumPy, anything else as CSV.
        return_times: also return the ``t`` column (``(T,)``, or None when the file has none).

    Returns:
        ``(T, 2)`` or ``(T, 3)`` float64 positions, or ``(positions, times)`` with
        ``return_times=True``.

    Raises:
        ValueError: missing/unreadable/malformed file (the message names the file and, for a
        CSV, the line), an unknown header, wrong shape, NaN/inf, fewer than 2 points, or a
        ``t`` column that is not strictly increasing.

    Example:
        >>> import tempfile, os
        >>> folder = tempfile.mkdtemp()
        >>> f = os.path.join(folder, "line.csv")
        >>> save_trajectory(f, [[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]])
        >>> load_trajectory(f).shape
        (3, 2)
        >>> g = os.path.join(folder, "helix.csv")
        >>> rows = ["t,x,y,z", "0.0,0.01,0.0,0.0", "0.05,0.0,0.01,0.002", "0.1,-0.01,0.0,0.004"]
        >>> with open(g, "w") as fh:
        ...     _ = fh.write("\\n".join(rows))
        >>> load_trajectory(g)[:, 2]
        array([0.   , 0.002, 0.004])
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"cannot read trajectory file {path}: no such file")
    pos, t = _read_npy(path) if path.suffix.lower() == ".npy" else _read_csv(path)
    pos = as_trajectory(pos, f"trajectory in {path}")
    if t is not None:
        try:
            t = _check_times(t, pos.shape[0])
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
    return (pos, t) if return_times else pos


def save_trajectory(path, positions, dt: float = DEFAULT_DT, *, decimals: int | None = None):
    """Write ``positions`` ``(T, 2)`` or ``(T, 3)`` with times ``k*dt``, atomically.

    The suffix picks the format: ``.npy`` stores a ``(T, 3)`` ``[t, x, y]`` or ``(T, 4)``
    ``[t, x, y, z]`` array, anything else a CSV with header ``t,x,y`` or ``t,x,y,z``. The file
    is written to a temporary file in the same folder and moved into place, so a reader never
    sees half a file. :func:`load_trajectory` reads it back exactly.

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
        >>> load_trajectory(g).shape
        (2, 3)
    """
    pos = as_trajectory(positions, "positions")
    dt = positive(dt, "dt")
    path = Path(path)
    t = dt * np.arange(pos.shape[0])
    data = np.column_stack([t, pos])
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_open(path) as fh:
        if path.suffix.lower() == ".npy":
            np.save(fh, data, allow_pickle=False)
        else:
            fmt = "%.17g" if decimals is None else f"%.{int(decimals)}f"
            header = "t,x,y" if pos.shape[1] == 2 else "t,x,y,z"
            np.savetxt(fh, data, fmt=fmt, delimiter=",", header=header, comments="")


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
