"""A stroke drawn with the mouse, resampled with the pen speed to the fixed input rate."""

from __future__ import annotations

import numpy as np

from p2a.datasets.demos import resample


class Stroke:
    """Raw mouse samples of one stroke (``kind`` ``"demo"`` or ``"prompt"``).

    ``points(pen_speed, dt)`` gives the stroke as a trajectory: samples ``pen_speed*dt`` apart
    along the drawn polyline, i.e. what a pen moving at ``pen_speed`` would give at ``1/dt`` Hz.

    >>> s = Stroke("prompt", [(0, 0), (0.01, 0)])
    >>> s.points(pen_speed=0.02, dt=0.05).shape
    (11, 2)
    """

    def __init__(self, kind: str, raw=()):
        self.kind = kind
        self.raw: list[tuple[float, float]] = []
        for x, y in raw:
            self.add(x, y)

    def add(self, x, y) -> bool:
        """Append a mouse sample; repeated or non-finite ones are ignored. True if added."""
        if x is None or y is None or not (np.isfinite(x) and np.isfinite(y)):
            return False
        p = (float(x), float(y))
        if self.raw and self.raw[-1] == p:
            return False
        self.raw.append(p)
        return True

    @property
    def raw_array(self) -> np.ndarray:
        """The mouse samples as ``(N, 2)``."""
        return np.asarray(self.raw, dtype=np.float64).reshape(-1, 2)

    def points(self, pen_speed: float, dt: float) -> np.ndarray:
        """The stroke resampled by arc length, ``(T, 2)`` (fewer than 2 rows for a dot)."""
        if len(self.raw) < 2:
            return self.raw_array
        return resample(self.raw_array, pen_speed=pen_speed, dt=dt)

    def __len__(self) -> int:
        return len(self.raw)


def nan_joined(value) -> np.ndarray:
    """Strokes as one ``(N, 2)`` polyline with a NaN row between consecutive strokes, so that
    matplotlib draws no line across a pen-up move. ``value``: a
    :class:`~p2a.drawing.Drawing`, a list of ``(n, 2)`` arrays or one array (returned as is).

    >>> nan_joined([np.zeros((2, 2)), np.ones((1, 2))])[:, 0].tolist()
    [0.0, 0.0, nan, 1.0]
    """
    from p2a.drawing import Drawing

    if isinstance(value, Drawing):
        value = value.strokes
    elif isinstance(value, np.ndarray) or value is None:
        return np.zeros((0, 2)) if value is None else np.asarray(value, dtype=np.float64)
    parts = [np.asarray(s, dtype=np.float64).reshape(-1, 2) for s in value]
    parts = [p for p in parts if len(p)]
    if not parts:
        return np.zeros((0, 2))
    gap = np.full((1, 2), np.nan)
    out = [parts[0]]
    for p in parts[1:]:
        out += [gap, p]
    return np.vstack(out)


class Sketch:
    """A drawing made with one mouse button: its strokes, the pen lifting between them.

    ``kind`` is ``"demo"`` or ``"prompt"``; ``strokes`` (raw samples of each) and ``gaps``
    may start it off (a session, a script; ``lifted=False``: the last of them may go on).
    :meth:`begin` puts the pen down (a new stroke), :meth:`add` extends the stroke being
    drawn, :meth:`lift` lifts the pen; times are seconds on any clock, and the pen-up time
    between strokes becomes the drawing's gap.
    :meth:`value` is what the model gets: the single stroke's ``(T, 2)`` trajectory for a
    one-stroke sketch (exactly as before pen lifts existed), else a
    :class:`~p2a.drawing.Drawing` of the resampled strokes.

    >>> s = Sketch("prompt")
    >>> s.begin(0, 0, now=0.0); _ = s.add(0.01, 0); s.lift(now=0.5)
    >>> s.value(pen_speed=0.02, dt=0.05).shape        # one stroke: an array
    (11, 2)
    >>> s.begin(0, 0.01, now=0.75); _ = s.add(0.01, 0.01)
    >>> d = s.value(pen_speed=0.02, dt=0.05)
    >>> d.n_strokes, len(d), d.gaps, d.lifted         # two strokes: a Drawing, pen down
    (2, 22, (0.25,), False)
    """

    def __init__(self, kind: str, strokes=(), gaps=None, lifted: bool = True):
        self.kind = kind
        self.cut_short = not lifted  # given strokes whose last one may go on (a script's prompt)
        self.strokes: list[Stroke] = [Stroke(kind, s) for s in strokes]
        n = max(len(self.strokes) - 1, 0)
        self.gaps: list[float | None] = list(gaps)[:n] if gaps is not None else []
        self.gaps += [None] * (n - len(self.gaps))
        self.down = False
        self.lifted_at: float | None = None

    def begin(self, x, y, now: float) -> None:
        """Pen down at ``(x, y)``: a new stroke (the time since the last lift is its gap)."""
        if self.strokes:
            gap = None if self.lifted_at is None else max(float(now) - self.lifted_at, 0.0)
            self.gaps.append(gap)
        self.strokes.append(Stroke(self.kind, [(x, y)]))
        self.down = True
        self.cut_short = False

    def add(self, x, y) -> bool:
        """Extend the stroke being drawn; True if the sample was new."""
        return bool(self.down and self.strokes and self.strokes[-1].add(x, y))

    def lift(self, now: float) -> None:
        self.down = False
        self.lifted_at = float(now)

    @property
    def n_strokes(self) -> int:
        return len(self.strokes)

    def __len__(self) -> int:
        """Raw mouse samples over all strokes."""
        return sum(len(s) for s in self.strokes)

    @property
    def raw_strokes(self) -> list[np.ndarray]:
        return [s.raw_array for s in self.strokes]

    @property
    def raw_array(self) -> np.ndarray:
        """The mouse samples, NaN rows between strokes (for drawing on the board)."""
        return nan_joined(self.raw_strokes)

    def point_strokes(self, pen_speed: float, dt: float) -> list[np.ndarray]:
        """Each stroke resampled by arc length (a dot stays one sample)."""
        return [s.points(pen_speed, dt) for s in self.strokes]

    def samples(self, pen_speed: float, dt: float) -> int:
        """Resampled samples over all strokes."""
        return sum(len(p) for p in self.point_strokes(pen_speed, dt))

    def value(self, pen_speed: float, dt: float):
        """The model's input: ``(T, 2)`` for one stroke, a Drawing for several, ``lifted``
        while the pen is up (its last stroke is finished). One stroke stays an array with
        the pen up too: a first stroke cut short cannot be told from a finished one, and a
        one-stroke skill drawn in part must still be completed."""
        from p2a.drawing import Drawing

        pts = self.point_strokes(pen_speed, dt)
        if len(pts) == 1:
            return pts[0]
        return Drawing(pts, self.gaps, lifted=not (self.down or self.cut_short))
