"""Strokes on the board with the pen lifted between them: board knots (u, v, h) that draw each
stroke on the board (h = 0) and travel between strokes in the air, and which knot-to-knot
segments have the pen down.

Between two strokes the pen goes straight up to the clearance height, straight across at that
height and straight down to :data:`APPROACH` above the next stroke's first sample, each leg
eased (smootherstep spacing: it starts and ends at rest) and walked at ``speed`` on average
or slower, one knot per ``dt``; the last few millimetres it goes down slowly
(:data:`APPROACH_SPEED`), so that it lands without bouncing off the board.
A stroke's first and last knot are doubled (a dwell of one period), so that the curve through
the knots (:class:`~p2a.sim.physics.reference.PathReference`, Catmull-Rom) leaves and meets
the board vertically: the pen lays no ink on its way up or down.

Example:
    >>> import numpy as np
    >>> bar = np.c_[np.linspace(0.0, 0.01, 3), np.zeros(3)]
    >>> dot = np.array([[0.02, 0.0]])
    >>> path = stroke_path(np.zeros(3), [bar, dot], clearance=0.01, speed=0.1, dt=0.05)
    >>> path.n_strokes, int(path.down.sum()), float(path.knots[:, 2].max())
    (2, 5, 0.01)
    >>> set(path.stroke[path.knots[:, 2] > 0].tolist())     # every knot in the air travels
    {-1}
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StrokePath", "stroke_path", "travel_knots", "eased", "split_at", "down_fraction_index",
           "StrokeRecorder", "TRAVEL", "LIFT"]

#: the stroke label of a knot in the air (travelling between strokes)
TRAVEL = -1
#: the ink phase of the robot's travel between strokes: ink laid in it is stray
LIFT = "lift"


def eased(n: int) -> np.ndarray:
    """``n`` fractions (0, 1] of a leg, smootherstep-spaced (6x⁵ − 15x⁴ + 10x³): from rest
    to rest, the last step about 10/n³ of the leg, so the pen meets the board slowly.

    >>> eased(4).round(3).tolist()
    [0.104, 0.5, 0.896, 1.0]
    """
    if n < 1:
        raise ValueError(f"a leg needs at least 1 knot, got {n}")
    x = np.arange(1, n + 1) / n
    return x * x * x * (x * (6 * x - 15) + 10)


#: the shortest time a leg of the travel (up, across, down) takes (s): the arm's height above
#: the board responds to a jump in commanded speed with an overshoot that rings for about
#: 0.7 s, so a leg changes speed gently enough for a teleoperator's 20 Hz velocity commands
LEG_TIME = 0.6


#: the pen comes down to this height above the board (m) at the travel's pace, and from there
#: onto the board at APPROACH_SPEED (m/s), so that it lands without bouncing off
APPROACH, APPROACH_SPEED = 0.005, 0.01


def _leg(a: np.ndarray, b: np.ndarray, speed: float, dt: float) -> np.ndarray:
    """Knots after ``a`` up to ``b`` (both (3,)), eased, at ``speed`` on average or slower
    (taking at least :data:`LEG_TIME`)."""
    length = float(np.linalg.norm(b - a))
    if length <= 0.0:
        return np.zeros((0, 3))
    n = max(int(np.ceil(LEG_TIME / dt - 1e-9)), int(np.ceil(length / (speed * dt))), 2)
    return a + (b - a) * eased(n)[:, None]


def travel_knots(a, b, clearance: float, speed: float, dt: float) -> np.ndarray:
    """Knots (M, 3) from the pen at ``a`` (u, v, h) to board point ``b`` (u, v[, 0]): up to
    ``clearance`` above the board (unless higher already), across, down; ``a`` not included,
    ``b`` (h = 0) last. ``clearance`` 0 slides the pen across the board (no lift).

    >>> k = travel_knots([0.0, 0.0, 0.0], [0.03, 0.0], clearance=0.02, speed=0.2, dt=0.05)
    >>> k[-1].tolist(), len(k), float(k[-2, 2]) < 1e-3       # the last step down is short
    ([0.03, 0.0, 0.0], 46, True)
    """
    a = np.asarray(a, float).reshape(3)
    b = np.array([*np.asarray(b, float).ravel()[:2], 0.0])
    speed, dt, clearance = float(speed), float(dt), float(clearance)
    if speed <= 0 or dt <= 0 or clearance < 0:
        raise ValueError("travel needs speed > 0, dt > 0 and clearance >= 0")
    top = max(clearance, float(a[2]))
    up = np.array([a[0], a[1], top])
    over = np.array([b[0], b[1], top])
    legs = [_leg(a, up, speed, dt), _leg(up, over, speed, dt)]
    if top > APPROACH:               # down to just above the board, then slowly onto it
        near = b + [0.0, 0.0, APPROACH]
        n = max(1, int(np.ceil(APPROACH / (APPROACH_SPEED * dt))))
        legs += [_leg(over, near, speed, dt), near + (b - near) * (np.arange(1, n + 1) / n)[:, None]]
    else:
        legs.append(_leg(over, b, speed, dt))
    knots = np.concatenate(legs)
    return knots if len(knots) else b[None]


@dataclass(frozen=True)
class StrokePath:
    """Board knots with the pen up between strokes.

    Attributes:
        knots: (K, 3) u, v, h, one per sample period.
        stroke: (K,) the stroke each knot draws (0, 1, ... in the order given), ``TRAVEL``
            (-1) for a knot in the air or the starting pen above the board.
        source: (K,) the index, into all the strokes' samples concatenated, of the sample a
            knot is (-1: a travel knot, a dwell's copy, or the start).

    A segment (knot i → i + 1) has the pen down when both knots draw the same stroke.
    """

    knots: np.ndarray
    stroke: np.ndarray
    source: np.ndarray

    @property
    def down(self) -> np.ndarray:
        """(K − 1,) bool: segment i is drawn with the pen on the board."""
        s = self.stroke
        return (s[:-1] >= 0) & (s[:-1] == s[1:])

    @property
    def n_strokes(self) -> int:
        """How many strokes the path draws (a stroke of one knot still touches the board)."""
        return len(np.unique(self.stroke[self.stroke >= 0]))

    def prefix(self, n: int) -> StrokePath:
        """The first ``n`` knots."""
        return StrokePath(self.knots[:n], self.stroke[:n], self.source[:n])

    def lines(self) -> tuple[np.ndarray, np.ndarray]:
        """The path's pen-down and pen-up parts as (u, v) polylines (each (M, 2)), their
        pieces apart (NaN rows between them), for a picture."""
        down = self.down
        return _pieces(self.knots[:, :2], down), _pieces(self.knots[:, :2], ~down)

    def segment_speed(self, speed) -> np.ndarray:
        """(K − 1,) speed of each segment: a pen-down segment arriving at predicted sample j
        keeps ``speed[j]`` (the gate's), every other segment (travel, dwell) 1."""
        speed = np.asarray(speed, float)
        out = np.ones(len(self.knots) - 1)
        arrive = self.source[1:]
        use = self.down & (arrive >= 0)
        out[use] = speed[arrive[use]]
        return out


def _pieces(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """The runs of ``segments`` (K − 1,) bool of a polyline (K, 2), NaN rows between runs."""
    out: list = []
    for i in np.nonzero(segments)[0]:
        if out and np.array_equal(out[-1], points[i]):
            out.append(points[i + 1])
            continue
        if out:
            out.append(np.full(2, np.nan))
        out += [points[i], points[i + 1]]
    return np.array(out).reshape(-1, 2)


def _append(parts: list, knots, stroke: int, source) -> None:
    knots = np.atleast_2d(np.asarray(knots, float))
    parts.append((knots, np.full(len(knots), stroke), np.broadcast_to(source, len(knots))))


def stroke_path(start, strokes, clearance: float, speed: float, dt: float,
                touch: float = 1e-3) -> StrokePath:
    """The knots from the pen at ``start`` (u, v, h) through ``strokes`` (each (n_i, 2) or
    (n_i, 3) on the board, in drawing order), lifting the pen between them (see the module).

    The first stroke continues from ``start`` with the pen down when ``start`` touches the
    board (h ≤ ``touch``); otherwise, or when it is empty (a prompt that ended at a lift), the
    pen travels to the next stroke first. Empty strokes are skipped.
    """
    start = np.asarray(start, float).reshape(3)
    pieces = [np.asarray(s, float).reshape(len(s), -1) if len(s) else np.zeros((0, 2))
              for s in strokes]
    offsets = np.concatenate([[0], np.cumsum([len(p) for p in pieces])])
    on_board = abs(start[2]) <= touch
    first = 0 if on_board and len(pieces) and len(pieces[0]) else TRAVEL
    parts: list = []
    _append(parts, start, first, -1)
    for j, piece in enumerate(pieces):
        if not len(piece):
            continue
        flat = np.column_stack([piece[:, :2], np.zeros(len(piece))])
        ids = offsets[j] + np.arange(len(piece))
        if j == 0 and first == 0:
            _append(parts, flat, 0, ids)
            continue
        last_knot, last_stroke = parts[-1][0][-1], int(parts[-1][1][-1])
        if last_stroke >= 0:                               # leave the board vertically
            _append(parts, last_knot, last_stroke, -1)
        hop = travel_knots(last_knot, flat[0], clearance, speed, dt)
        _append(parts, hop[:-1], TRAVEL, -1)
        _append(parts, flat[:1], j, ids[0])
        _append(parts, flat[:1], j, -1)                    # meet the board vertically
        _append(parts, flat[1:], j, ids[1:])
    knots, stroke, source = (np.concatenate([p[i] for p in parts]) for i in range(3))
    return StrokePath(knots, stroke.astype(int), source.astype(int))


def split_at(lengths, n: int) -> list[tuple[int, int]]:
    """The (start, stop) ranges of strokes of ``lengths`` samples within the first ``n`` of
    them concatenated; strokes past ``n`` are left out (an empty first stroke is kept).

    >>> split_at([0, 3, 4], 5)
    [(0, 0), (0, 3), (3, 5)]
    """
    out, at = [], 0
    for i, m in enumerate(lengths):
        if at >= n and (i > 0 or m > 0):
            break
        out.append((at, min(at + int(m), n)))
        at += int(m)
    return out


def down_fraction_index(path: StrokePath, fraction: float) -> int:
    """The first knot of ``path`` by which the pen has drawn ``fraction`` (0, 1] of its
    pen-down length (as :meth:`p2a.drawing.Drawing.cut` cuts a drawing by arc length).

    >>> bar = np.c_[np.linspace(0.0, 0.01, 3), np.zeros(3)]
    >>> p = stroke_path(np.zeros(3), [bar, bar + [0.03, 0.0]], 0.01, 0.1, 0.05)
    >>> i = down_fraction_index(p, 0.5); int(p.stroke[i]), p.knots[i, :2].tolist()
    (0, [0.01, 0.0])
    """
    seg = np.linalg.norm(np.diff(path.knots[:, :2], axis=0), axis=1) * path.down
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    target = float(fraction) * cum[-1]
    return int(np.searchsorted(cum, target - 1e-12 * max(target, 1.0)))


class StrokeRecorder:
    """A measured prompt, stroke by stroke: samples taken while the pen touches the board
    (:meth:`add` with a sample); a sample tick with the pen lifted (:meth:`add` with None and
    ``lifted``: clearly above the board, not just bouncing as it lands) ends the stroke.
    :meth:`drawing` gives the prompt, with the pen-up gaps measured.

    >>> rec = StrokeRecorder()
    >>> for t, s, up in ((0.0, [0, 0], False), (0.05, [1, 0], False), (0.1, None, False),
    ...                  (0.15, [1.5, 0], False), (0.2, None, True), (0.3, [2, 0], False)):
    ...     rec.add(t, s, up)
    >>> d = rec.drawing(); d.n_strokes, len(rec), d.gaps
    (2, 4, (0.15,))
    """

    def __init__(self) -> None:
        self._strokes: list[list] = []
        self._times: list[list[float]] = []
        self._open = False

    def add(self, t: float, sample, lifted: bool = True) -> None:
        if sample is None:
            self._open = self._open and not lifted
            return
        if not self._open:
            self._strokes.append([])
            self._times.append([])
            self._open = True
        self._strokes[-1].append(np.asarray(sample, float))
        self._times[-1].append(float(t))

    def __len__(self) -> int:
        return sum(len(s) for s in self._strokes)

    def drawing(self, dim: int = 2):
        """The prompt as a :class:`~p2a.drawing.Drawing` ((0, ``dim``) array while empty)."""
        from p2a.drawing import Drawing

        if not self._strokes:
            return np.zeros((0, dim))
        gaps = [max(b[0] - a[-1], 0.0) for a, b in zip(self._times[:-1], self._times[1:])]
        return Drawing([np.array(s) for s in self._strokes], gaps)
