"""A broad, deterministic corpus of planar demonstrations unlike the LASA benchmark.

The corpus exists so that accuracy claims about the core can be checked on shapes that the
LASA handwriting set does not contain: closed curves, sharp corners and cusps, strokes that
cross or nearly touch themselves, spirals, figure-eights, very short and very long demos, and
seeded random curves. Every shape belongs to one of :data:`KINDS`:

``closed``
    curves that return exactly to their first sample (circle, ellipse, superellipse, rounded
    square, limaçon, cardioid, epitrochoid "flower", heart).
``cornered``
    polygons, stars and letters with sharp corners (triangle, square, pentagon, 5- and 7-point
    stars, pentagram, zig-zag, "L", "Z", "W") and curves with cusps (astroid, deltoid, cycloid).
``self_approaching``
    open strokes that cross themselves or pass within a few percent of their size of an
    earlier part (cursive "e" and "l" loops, hairpin, serpentine, open trefoil knot, pretzel,
    alpha loop, a loop that just misses its start).
``spiral``
    Archimedean, logarithmic, Fermat, hyperbolic and elliptic spirals, inward and outward, and
    a clothoid; each winds more than one full turn.
``figure_eight``
    lemniscates of Bernoulli and Gerono, Lissajous curves, roses, lop-sided and open eights.
``short``
    very short demos (40-60 samples) of simple strokes: arc, hook, check mark, "C", "S", "U",
    one wave, a swoosh.
``long``
    very long demos (800-1200 samples): cursive loop chains, a ring of loops, a long spiral,
    a spirograph, a chirp, a chain of eights and a long random spline (seeded).
``random_smooth``
    cubic splines through random control points (open random walks and closed random blobs).
``random_cornered``
    random polylines whose corners are, at random, sharp or rounded by circular fillets.

Sampling. Each curve is first built exactly, as dense polylines in arbitrary units, then
resampled **by arc length** with :func:`p2a.geometry.paths.arc_length_resample`, as a pen moving at
constant speed and sampled at 20 Hz would give. A corner or cusp is never smoothed: the
curve is cut there into pieces, every piece gets a whole number of equal steps (the counts
apportioned by length so the step is nearly the same everywhere) and the corner itself is a
sample. Typical demos have 150-300 samples, ``short`` ones 40-60 and ``long`` ones 800-1200.
Because a step is a chord of the curve, consecutive sample distances on a bend are a little
shorter than on a straight line; everywhere the ratio of the longest to the shortest step
stays below 1.5.

Pose. Each shape is turned by its own angle, scaled so the longest side of its bounding box
is between 0.10 and 0.20 m (a whiteboard drawing) and placed with its box centre within 5 cm
of the origin, so shapes start at different places and headings. The pose and sample count
of a named, fixed shape depend only on its name; ``seed`` changes only the seeded random
shapes (the ``random_smooth`` and ``random_cornered`` kinds and ``long_random_spline``).

Split. Within each kind, shapes alternate between the ``"dev"`` and ``"test"`` halves in
corpus order, so both halves hold every kind.

Example:
    >>> from p2a.datasets.corpus import corpus, get_shape
    >>> shapes = corpus()
    >>> len(shapes) >= 60
    True
    >>> star = get_shape("star5")
    >>> star.kind, star.points.shape[1]
    ('cornered', 2)
"""

from __future__ import annotations

import zlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.special import fresnel

from p2a.geometry.paths import arc_length_resample
from p2a.geometry.similarity import rotation

__all__ = ["KINDS", "HALVES", "CorpusShape", "corpus", "corpus_names", "get_shape", "plot_corpus"]

KINDS: tuple[str, ...] = ("closed", "cornered", "self_approaching", "spiral", "figure_eight", "short", "long",
                          "random_smooth", "random_cornered")
"""The kinds of shape in the corpus, in corpus order."""

HALVES: tuple[str, ...] = ("dev", "test")
"""The two halves of the corpus split."""

_DENSE = 4000            # parameter samples per smooth piece before the arc-length resample
_SIZE = (0.10, 0.20)     # longest side of the bounding box, metres
_OFFSET = 0.05           # bounding-box centre within this of the origin, metres
_SAMPLES = {"short": (40, 60), "long": (850, 1150)}
_TYPICAL = (150, 300)


@dataclass(frozen=True)
class CorpusShape:
    """One demonstration of the corpus.

    Attributes:
        name: unique name, e.g. ``"star5"`` or ``"random_smooth_03"``.
        kind: one of :data:`KINDS`.
        half: ``"dev"`` or ``"test"``.
        points: ``(T, 2)`` float64 positions in metres, equally spaced along the curve.

    >>> s = get_shape("circle")
    >>> s.name, s.kind, s.half, s.points.dtype
    ('circle', 'closed', 'dev', dtype('float64'))
    """

    name: str
    kind: str
    half: str
    points: np.ndarray


# --------------------------------------------------------------------------- building blocks
# A builder returns a list of dense polylines ("pieces"); consecutive pieces share their end
# points, and the joints between pieces are the corners and cusps that must stay sharp.


def _curve(f: Callable[[np.ndarray], tuple], t0: float, t1: float, breaks: Iterable[float] = ()) -> list:
    """Pieces of the parametric curve ``f(t) -> (x, y)`` on ``[t0, t1]``, cut at ``breaks``."""
    cuts = [t0] + sorted(b for b in breaks if t0 < b < t1) + [t1]
    pieces = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        t = np.linspace(a, b, _DENSE)
        x, y = f(t)
        pieces.append(np.column_stack([np.broadcast_to(x, t.shape), np.broadcast_to(y, t.shape)]))
    return pieces


def _polar(r: Callable[[np.ndarray], np.ndarray], th0: float, th1: float,
           breaks: Iterable[float] = ()) -> list:
    """Pieces of the polar curve ``radius = r(angle)`` for angles ``th0 -> th1``."""
    def xy(t):
        rad = r(t)
        return rad * np.cos(t), rad * np.sin(t)
    if th1 < th0:                                   # drawn clockwise: build forwards, then reverse
        return [p[::-1] for p in _curve(xy, th1, th0, breaks)[::-1]]
    return _curve(xy, th0, th1, breaks)


def _arc(center, radius: float, a0: float, a1: float) -> np.ndarray:
    """Dense circular arc from angle ``a0`` to ``a1`` (either direction)."""
    a = np.linspace(a0, a1, max(8, int(abs(a1 - a0) / np.pi * 400)))
    return np.asarray(center, float) + radius * np.column_stack([np.cos(a), np.sin(a)])


def _join(*parts) -> np.ndarray:
    """One smooth piece from polylines laid end to end (each starts where the last ended)."""
    return np.concatenate([np.atleast_2d(np.asarray(p, float)) for p in parts])


def _fillet_polyline(vertices, radii=None) -> list:
    """Pieces of a polyline whose interior vertex ``i`` is rounded by a circular fillet of radius
    ``radii[i - 1]`` (0: a sharp corner, where the polyline is cut into a new piece)."""
    v = np.asarray(vertices, float)
    radii = np.zeros(len(v) - 2) if radii is None else np.asarray(radii, float)
    pieces, current = [], [v[:1]]
    for i in range(1, len(v) - 1):
        a, b = v[i] - v[i - 1], v[i + 1] - v[i]
        a, b = a / np.hypot(*a), b / np.hypot(*b)
        turn = np.arctan2(a[0] * b[1] - a[1] * b[0], a @ b)
        if radii[i - 1] <= 0 or abs(turn) < 1e-9:
            current.append(v[i:i + 1])
            pieces.append(np.concatenate(current))
            current = [v[i:i + 1]]
            continue
        r = radii[i - 1]
        d = r * np.tan(abs(turn) / 2)                # tangent length from the vertex
        t1 = v[i] - a * d
        left = np.sign(turn) * np.array([-a[1], a[0]])
        center = t1 + left * r
        start = np.arctan2(*(t1 - center)[::-1])
        current.append(_arc(center, r, start, start + turn))
    current.append(v[-1:])
    pieces.append(np.concatenate(current))
    return pieces


def _spline(points, closed: bool = False) -> list:
    """One smooth piece: a cubic spline through ``points``, parametrised by chord length."""
    p = np.asarray(points, float)
    if closed:
        p = np.vstack([p, p[:1]])
    u = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    cs = CubicSpline(u, p, bc_type="periodic" if closed else "not-a-knot")
    return [cs(np.linspace(0.0, u[-1], _DENSE * 2))]


def _trochoid(drift: float, loop: float, height: float, t0: float, t1: float) -> list:
    """Loops along a line: ``x = drift * t - loop * sin t``, ``y = height * cos t``."""
    return _curve(lambda t: (drift * t - loop * np.sin(t), height * np.cos(t)), t0, t1)


def _regular(n_sides: int, radius: float = 1.0, phase: float = 0.0, inner: float | None = None) -> np.ndarray:
    """Closed vertex list of a regular polygon, or of a star with ``inner`` radius."""
    if inner is None:
        a = phase + 2 * np.pi * np.arange(n_sides + 1) / n_sides
        r = np.full(a.shape, radius)
    else:
        a = phase + np.pi * np.arange(2 * n_sides + 1) / n_sides
        r = np.where(np.arange(2 * n_sides + 1) % 2 == 0, radius, inner)
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def _random_walk(rng: np.random.Generator, n: int, turn: tuple[float, float]) -> np.ndarray:
    """``n`` points of a planar walk: steps of length 0.6-1.4, turns of ``turn`` (rad) either way."""
    heading = rng.uniform(0.0, 2 * np.pi)
    pts = [np.zeros(2)]
    for i in range(n - 1):
        if i:
            heading += rng.choice([-1.0, 1.0]) * rng.uniform(*turn)
        pts.append(pts[-1] + rng.uniform(0.6, 1.4) * np.array([np.cos(heading), np.sin(heading)]))
    return np.array(pts)


def _random_blob(rng: np.random.Generator, n: int) -> list:
    """A closed spline through ``n`` points at random radii around a circle."""
    a = 2 * np.pi * np.arange(n) / n + rng.uniform(-0.25, 0.25, n) * 2 * np.pi / n
    r = rng.uniform(0.55, 1.0, n)
    pts = np.column_stack([r * np.cos(a), r * np.sin(a)])
    return _spline(np.roll(pts, rng.integers(n), axis=0), closed=True)


# --------------------------------------------------------------------------- the shapes


def _pentagram() -> np.ndarray:
    a = np.pi / 2 + 4 * np.pi * np.arange(6) / 5        # every second vertex of a pentagon
    return np.column_stack([np.cos(a), np.sin(a)])


def _hairpin(gap: float = 0.03) -> list:
    up = [[0.0, 0.0], [0.0, 1.0]]
    turn = _arc([gap / 2, 1.0], gap / 2, np.pi, 0.0)
    leg = np.array([[gap, 1.0], [gap, 0.25]])
    kick = _fillet_polyline([[gap, 0.25], [gap, 0.05], [gap + 0.35, -0.05]], [0.12])[0]
    return [_join(up, turn, leg, kick)]


def _meander(gap: float = 0.035, legs: int = 4) -> list:
    parts, x = [], 0.0
    for k in range(legs):
        y0, y1 = (0.0, 1.0) if k % 2 == 0 else (1.0, 0.0)
        parts.append([[x, y0], [x, y1]])
        if k < legs - 1:
            sweep = (np.pi, 0.0) if k % 2 == 0 else (-np.pi, 0.0)
            parts.append(_arc([x + gap / 2, y1], gap / 2, *sweep))
            x += gap
    return [_join(*parts)]


def _pretzel() -> list:
    """From one end, up through the twist, round the left lobe, along the belly, round the right
    lobe, back through the twist, to the other end resting on the belly."""
    arm = [(0.42, -0.76), (0.15, -0.4), (0.0, -0.15), (-0.2, 0.15), (-0.28, 0.55), (-0.55, 0.85),
           (-0.92, 0.65), (-1.0, 0.1), (-0.75, -0.55)]
    back = [(-x, y) for x, y in arm[::-1]]
    return _spline(arm + [(0.0, -0.92)] + back)


def _heart(t0: float) -> list:
    def f(t):
        return (16 * np.sin(t) ** 3,
                13 * np.cos(t) - 5 * np.cos(2 * t) - 2 * np.cos(3 * t) - np.cos(4 * t))
    return _curve(f, t0, t0 + 2 * np.pi, breaks=[np.pi, 2 * np.pi])


def _cursive_mixed() -> list:
    def f(t):
        d = 1.9 + 0.35 * np.sin(0.45 * t)
        return t - d * np.sin(t), (3.0 + 1.6 * np.sin(0.31 * t + 1.0)) * np.cos(t)
    return _curve(f, -np.pi, 9.2 * np.pi)


def _ring_of_loops() -> list:
    def f(t):
        return 4 * np.cos(t / 10) + 1.3 * np.cos(t), 4 * np.sin(t / 10) + 1.3 * np.sin(t)
    return _curve(f, 0.0, 16 * np.pi)


def _chirp() -> list:
    return _curve(lambda t: (t, (0.5 + 0.05 * t) * np.sin(1.5 * t + 0.15 * t ** 2)), 0.0, 10.0)


def _short_hook() -> list:
    return [_join([[0.0, 1.0], [0.0, 0.3]], _arc([-0.25, 0.3], 0.25, 0.0, -1.2 * np.pi))]


def _loop(f: Callable[[np.ndarray], tuple], t0: float, breaks: Iterable[float] = (),
          period: float = 2 * np.pi) -> list:
    """Pieces of one period of the closed curve ``f``, started at parameter ``t0``."""
    return _curve(f, t0, t0 + period, breaks)


def _lemniscate(t: np.ndarray) -> np.ndarray:
    return np.array([np.cos(t), np.sin(t) * np.cos(t)]) / (1 + np.sin(t) ** 2)


cos, sin, _P = np.cos, np.sin, np.pi

# (name, kind, builder): a builder takes a random generator (used only by the seeded shapes).
_FIXED: list[tuple[str, str, Callable[[np.random.Generator], list]]] = [
    # closed
    ("circle", "closed", lambda g: _loop(lambda t: (cos(t), sin(t)), 0.7)),
    ("ellipse", "closed", lambda g: _loop(lambda t: (1.6 * cos(t), -sin(t)), 2.0)),
    ("superellipse", "closed",
     lambda g: _loop(lambda t: (1.3 * cos(t), sin(t)) / (cos(t) ** 4 + sin(t) ** 4) ** 0.25, 0.3)),
    ("rounded_square", "closed",
     lambda g: _fillet_polyline([[0, -1], [1, -1], [1, 1], [-1, 1], [-1, -1], [0, -1]], [0.3] * 4)),
    ("limacon", "closed", lambda g: _polar(lambda t: 0.5 + cos(t), 1.0, 1.0 + 2 * _P)),
    ("cardioid", "closed", lambda g: _polar(lambda t: 1 - cos(t), 2.5 + 2 * _P, 2.5, breaks=[2 * _P])),
    ("flower", "closed",
     lambda g: _loop(lambda t: (5 * cos(t) - 0.55 * cos(5 * t), 5 * sin(t) - 0.55 * sin(5 * t)), 0.4)),
    ("heart", "closed", lambda g: _heart(0.6)),
    # cornered
    ("triangle", "cornered", lambda g: _fillet_polyline(_regular(3, phase=_P / 2))),
    ("square", "cornered", lambda g: _fillet_polyline([[0, 1], [-1, 1], [-1, -1], [1, -1], [1, 1], [0, 1]])),
    ("pentagon", "cornered", lambda g: _fillet_polyline(_regular(5, phase=0.3))),
    ("star5", "cornered", lambda g: _fillet_polyline(_regular(5, phase=_P / 2, inner=0.42))),
    ("star7", "cornered", lambda g: _fillet_polyline(_regular(7, phase=0.2, inner=0.55)[::-1])),
    ("pentagram", "cornered", lambda g: _fillet_polyline(_pentagram())),
    ("zigzag", "cornered",
     lambda g: _fillet_polyline(np.column_stack([np.arange(7) * 0.5, 0.6 * (np.arange(7) % 2)]))),
    ("letter_L", "cornered", lambda g: _fillet_polyline([[0, 1.4], [0, 0], [0.8, 0]])),
    ("letter_Z", "cornered", lambda g: _fillet_polyline([[0, 1], [0.8, 1], [0, 0], [0.8, 0]])),
    ("letter_W", "cornered", lambda g: _fillet_polyline([[0, 1], [0.25, 0], [0.5, 0.7], [0.75, 0], [1, 1]])),
    ("astroid", "cornered",                                 # cusps every quarter turn
     lambda g: _loop(lambda t: (cos(t) ** 3, sin(t) ** 3), 0.4, breaks=_P / 2 * np.arange(1, 5))),
    ("deltoid", "cornered",                                 # cusps every third of a turn
     lambda g: _loop(lambda t: (2 * cos(t) + cos(2 * t), 2 * sin(t) - sin(2 * t)), 1.0,
                     breaks=2 * _P / 3 * np.arange(1, 4))),
    ("cycloid", "cornered",                                 # cusps where the rolling point touches down
     lambda g: _curve(lambda t: (t - sin(t), 1 - cos(t)), 0.8 * _P, 5.3 * _P, breaks=[2 * _P, 4 * _P])),
    # self_approaching
    ("loop_e", "self_approaching", lambda g: _trochoid(1.0, 2.2, 1.6, -2.6, 2.75)),
    ("loop_l", "self_approaching", lambda g: _trochoid(1.0, 1.8, 4.0, -2.5, 2.6)),
    ("hairpin", "self_approaching", lambda g: _hairpin()),
    ("meander", "self_approaching", lambda g: _meander()),
    ("open_knot", "self_approaching",                       # a trefoil knot's shadow, not quite closed
     lambda g: _curve(lambda t: (sin(t) + 2 * sin(2 * t), cos(t) - 2 * cos(2 * t)), 0.5, 0.2 + 2 * _P)),
    ("pretzel", "self_approaching", lambda g: _pretzel()),
    ("alpha_loop", "self_approaching",                      # the nodal cubic y^2 = x^2 (x + 1)
     lambda g: _curve(lambda t: (t ** 2 - 1, t * (t ** 2 - 1)), -1.45, 1.45)),
    ("near_miss_loop", "self_approaching",
     lambda g: _polar(lambda t: 1 - 0.03 * t / (2 * _P), 0.0, 2 * _P + 0.6)),
    # spiral
    ("archimedean_out", "spiral", lambda g: _polar(lambda t: t, 0.5 * _P, 6.5 * _P)),
    ("archimedean_in", "spiral", lambda g: _polar(lambda t: -t, 5.8 * _P, 0.8 * _P)),
    ("log_out", "spiral", lambda g: _polar(lambda t: np.exp(0.15 * t), 0.0, 5 * _P)),
    ("log_in", "spiral", lambda g: _polar(lambda t: np.exp(0.2 * t), 0.0, -4.5 * _P)),
    ("fermat", "spiral", lambda g: _polar(np.sqrt, 0.3, 6 * _P)),
    ("hyperbolic", "spiral", lambda g: _polar(lambda t: 1 / t, 1.2, 5 * _P)),
    ("elliptic_spiral", "spiral", lambda g: _curve(lambda t: (1.6 * t * cos(t), -t * sin(t)), _P, 5 * _P)),
    ("clothoid", "spiral", lambda g: _curve(lambda t: fresnel(t)[::-1], 0.0, 2.6)),
    # figure_eight
    ("lemniscate_bernoulli", "figure_eight", lambda g: _loop(_lemniscate, 0.3)),
    ("lemniscate_gerono", "figure_eight", lambda g: _loop(lambda t: (sin(t) * cos(t), -cos(t)), 1.0)),
    ("trefoil_rose", "figure_eight", lambda g: _polar(lambda t: cos(3 * t), 0.2, 0.2 + _P)),
    ("quadrifolium", "figure_eight", lambda g: _polar(lambda t: sin(2 * t), 2 * _P + 0.4, 0.4)),
    ("lissajous_3_2", "figure_eight", lambda g: _loop(lambda t: (sin(3 * t), sin(2 * t)), 0.2)),
    ("lissajous_skew", "figure_eight", lambda g: _loop(lambda t: (sin(t), sin(2 * t + 0.4)), 0.5)),
    ("lopsided_eight", "figure_eight",
     lambda g: _loop(lambda t: (cos(t) * (1 + 0.3 * cos(t)), sin(t) * cos(t) * (1 + 0.5 * cos(t))), 0.0)),
    ("open_eight", "figure_eight",                          # grows 12 % a lap, so it misses its start
     lambda g: _curve(lambda t: (1 + 0.12 * t / (2 * _P)) * _lemniscate(t), 0.0, 2 * _P + 0.7)),
    # short
    ("short_arc", "short", lambda g: [_arc([0, 0], 1.0, 0.2, 0.2 + 2 * _P / 3)]),
    ("short_hook", "short", lambda g: _short_hook()),
    ("short_check", "short", lambda g: _fillet_polyline([[0, 0.35], [0.3, 0], [1.0, 0.9]])),
    ("short_c", "short", lambda g: [_arc([0, 0], 1.0, 0.25 * _P, 1.75 * _P)]),
    ("short_s", "short", lambda g: [_join(_arc([0, 0.5], 0.5, 0.1 * _P, 1.5 * _P),
                                          _arc([0, -0.5], 0.5, 0.5 * _P, -0.9 * _P))]),
    ("short_u", "short",
     lambda g: [_join([[0, 1], [0, 0.4]], _arc([0.4, 0.4], 0.4, _P, 2 * _P), [[0.8, 1.0]])]),
    ("short_wave", "short", lambda g: _curve(lambda t: (t, 0.4 * sin(t)), 0.0, 2 * _P)),
    ("short_swoosh", "short", lambda g: _curve(lambda t: (t, 0.35 * t ** 2 - 0.1 * t ** 3), 0.0, 2.5)),
    # long
    ("long_cursive_loops", "long", lambda g: _trochoid(1.0, 1.5, 5.0, -_P, 9.3 * _P)),
    ("long_cursive_mixed", "long", lambda g: _cursive_mixed()),
    ("long_ring_of_loops", "long", lambda g: _ring_of_loops()),
    ("long_spiral", "long", lambda g: _polar(lambda t: t, 14 * _P, 1.5 * _P)),
    ("long_spirograph", "long",                             # a hypotrochoid, closed after three laps
     lambda g: _loop(lambda t: (2 * cos(t) + 5 * cos(2 * t / 3), 2 * sin(t) - 5 * sin(2 * t / 3)), 0.3,
                     period=6 * _P)),
    ("long_chirp", "long", lambda g: _chirp()),
    ("long_eights", "long", lambda g: _curve(lambda t: (sin(t) + 0.08 * t, 0.5 * sin(2 * t)), 0.0, 6 * _P)),
    ("long_random_spline", "long", lambda g: _spline(_random_walk(g, 26, (0.3, 1.6)))),
]

_RANDOM_COUNT = 8


def _random_smooth(g: np.random.Generator, i: int) -> list:
    if i % 2:
        return _random_blob(g, int(g.integers(6, 10)))
    return _spline(_random_walk(g, int(g.integers(5, 9)), (0.2, 1.9)))


def _random_cornered(g: np.random.Generator, i: int) -> list:
    walk = _random_walk(g, int(g.integers(5, 9)), (1.2, 2.6))
    seg = np.hypot(*np.diff(walk, axis=0).T)
    radii = []
    for k in range(1, len(walk) - 1):
        a, b = walk[k] - walk[k - 1], walk[k + 1] - walk[k]
        turn = abs(np.arctan2(a[0] * b[1] - a[1] * b[0], a @ b))
        rounded = k == 2 or (k > 2 and g.random() < 0.5)    # the first corner sharp, the second round
        room = 0.35 * min(seg[k - 1], seg[k])           # the fillet may eat this much of each side
        radii.append(g.uniform(0.4, 1.0) * room / np.tan(turn / 2) if rounded else 0.0)
    return _fillet_polyline(walk, radii)


def _specs() -> list[tuple[str, str, Callable | None, int]]:
    """(name, kind, builder, index among the random ones or -1) in corpus order."""
    specs = [(n, k, b, -1) for n, k, b in _FIXED]
    for kind, build in (("random_smooth", _random_smooth), ("random_cornered", _random_cornered)):
        specs += [(f"{kind}_{i:02d}", kind, build, i) for i in range(_RANDOM_COUNT)]
    order = {k: i for i, k in enumerate(KINDS)}
    return sorted(specs, key=lambda s: order[s[1]])     # stable: keeps the order within a kind


def split_halves(specs: list, kinds) -> dict[str, str]:
    """Name -> half for specs ``(name, kind, ...)``: within each kind, shapes alternate
    between dev and test in corpus order (shared with :mod:`p2a.datasets.space_corpus`)."""
    halves = {}
    for kind in kinds:
        for j, spec in enumerate(s for s in specs if s[1] == kind):
            halves[spec[0]] = HALVES[j % 2]
    return halves


def select_specs(specs: list, halves: dict, all_kinds, kinds, half) -> list:
    """The specs of ``kinds`` (a kind, several, or None for ``all_kinds``) in ``half`` (None:
    both); ``ValueError`` naming an unknown kind or half."""
    if isinstance(kinds, str):
        kinds = (kinds,)
    wanted = set(all_kinds if kinds is None else kinds)
    unknown = wanted - set(all_kinds)
    if unknown:
        raise ValueError(f"unknown kind(s) {sorted(unknown)}; choose from {list(all_kinds)}")
    if half is not None and half not in HALVES:
        raise ValueError(f"unknown half {half!r}; choose 'dev', 'test' or None")
    return [s for s in specs if s[1] in wanted and (half is None or halves[s[0]] == half)]


_SPECS = _specs()
_HALF = split_halves(_SPECS, KINDS)


# --------------------------------------------------------------------------- sampling and pose


def _apportion(lengths: np.ndarray, steps: int) -> np.ndarray:
    """Whole numbers of steps per piece, at least one each, summing to ``steps``, proportional
    to ``lengths`` (largest remainders)."""
    share = lengths / lengths.sum() * steps
    count = np.maximum(1, np.floor(share).astype(int))
    while count.sum() < steps:
        count[np.argmax(share - count)] += 1
    while count.sum() > steps:
        count[np.argmax(np.where(count > 1, count - share, -np.inf))] -= 1
    return count


def _resample(pieces: list, n: int) -> np.ndarray:
    """``n`` samples, equally spaced by arc length within each piece, every joint a sample."""
    lengths = np.array([np.hypot(*np.diff(p, axis=0).T).sum() for p in pieces])
    keep = [p for p, s in zip(pieces, lengths) if s > 0]
    counts = _apportion(lengths[lengths > 0], n - 1)
    out = [keep[0][:1]]
    for p, c in zip(keep, counts):
        out.append(arc_length_resample(p, int(c) + 1)[1:])
    return np.concatenate(out)


def _pose(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Turn by a random angle, scale to a random bounding-box size, centre near the origin."""
    p = (points - points.mean(axis=0)) @ rotation(rng.uniform(0.0, 2 * np.pi)).T
    lo, hi = p.min(axis=0), p.max(axis=0)
    p = (p - (lo + hi) / 2) * (rng.uniform(*_SIZE) / (hi - lo).max())
    return p + rng.uniform(-_OFFSET, _OFFSET, 2)


def shape_rngs(name: str, seed: int, seeded: bool) -> tuple[np.random.Generator, np.random.Generator]:
    """The generators of a corpus shape (its own draws, then its pose), keyed by its name —
    and by ``seed`` where the shape is ``seeded`` (random shapes), so fixed shapes never
    change with the seed. Shared with :mod:`p2a.datasets.space_corpus`."""
    key = zlib.crc32(name.encode())
    return (np.random.default_rng([seed, key] if seeded else [key]),
            np.random.default_rng([seed, key, 1] if seeded else [key, 1]))


def find_spec(specs: list, name: str, what: str, names_fn: str):
    """The spec (a tuple whose first item is its name) called ``name``; a ValueError naming it
    and ``names_fn``, the function that lists them, when there is none."""
    for spec in specs:
        if spec[0] == name:
            return spec
    raise ValueError(f"unknown {what} {name!r}; see {names_fn}()")


def _build(spec, seed: int) -> CorpusShape:
    name, kind, build, index = spec
    shape_rng, pose_rng = shape_rngs(name, seed, index >= 0 or name == "long_random_spline")
    pieces = build(shape_rng, index) if index >= 0 else build(shape_rng)
    n = int(pose_rng.integers(*_SAMPLES.get(kind, _TYPICAL), endpoint=True))
    points = _pose(_resample(pieces, n), pose_rng)
    return CorpusShape(name, kind, _HALF[name], np.ascontiguousarray(points, dtype=np.float64))


# --------------------------------------------------------------------------- public API


def _select(kinds, half) -> list:
    return select_specs(_SPECS, _HALF, KINDS, kinds, half)


def corpus(seed: int = 0, kinds: str | Iterable[str] | None = None,
           half: str | None = None) -> list[CorpusShape]:
    """The corpus shapes, in corpus order (grouped by kind, in :data:`KINDS` order).

    Args:
        seed: seed of the random shapes; the same seed always gives identical arrays.
        kinds: a kind or kinds to keep (default: all of :data:`KINDS`).
        half: ``"dev"`` or ``"test"`` to keep one half of the split (default: both).

    Returns:
        A list of :class:`CorpusShape`, each ``points`` of shape ``(T, 2)``.

    >>> spirals = corpus(kinds="spiral", half="test")
    >>> {s.kind for s in spirals}, {s.half for s in spirals}
    ({'spiral'}, {'test'})
    >>> all(40 <= len(s.points) <= 60 for s in corpus(kinds=["short"]))
    True
    """
    return [_build(s, seed) for s in _select(kinds, half)]


def corpus_names(kinds: str | Iterable[str] | None = None, half: str | None = None) -> list[str]:
    """Names of the corpus shapes (same order and filters as :func:`corpus`), built cheaply.

    >>> corpus_names(kinds="closed")[:3]
    ['circle', 'ellipse', 'superellipse']
    """
    return [s[0] for s in _select(kinds, half)]


def get_shape(name: str, seed: int = 0) -> CorpusShape:
    """The corpus shape called ``name`` (``seed`` as in :func:`corpus`).

    Raises:
        ValueError: naming ``name`` if there is no such shape.

    >>> get_shape("heart").points.shape[1]
    2
    >>> get_shape("nope")
    Traceback (most recent call last):
    ...
    ValueError: unknown corpus shape 'nope'; see p2a.datasets.corpus.corpus_names()
    """
    return _build(find_spec(_SPECS, name, "corpus shape", "p2a.datasets.corpus.corpus_names"), seed)


def plot_corpus(path, seed: int = 0, columns: int = 9) -> None:
    """Save a small-multiples figure of every shape (name, kind and half; start marked).

    Imports matplotlib (Agg) only when called: ``python -m p2a.datasets.corpus docs/corpus.png``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shapes = corpus(seed)
    rows = -(-len(shapes) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(1.9 * columns, 2.0 * rows))
    colours = dict(zip(KINDS, plt.get_cmap("tab10").colors))
    for ax in axes.flat:
        ax.set_axis_off()
    for ax, s in zip(axes.flat, shapes):
        ax.plot(*s.points.T, "-", lw=0.9, color=colours[s.kind])
        ax.plot(*s.points[0], "o", ms=4, color="k")
        ax.plot(*s.points[min(3, len(s.points) - 1)], ">", ms=2.5, color="k")
        ax.set_aspect("equal")
        ax.set_title(f"{s.name}\n{s.kind} · {s.half} · {len(s.points)}", fontsize=6.5)
    fig.suptitle(f"p2a corpus (seed {seed}): {len(shapes)} shapes; black dot = start", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    import sys

    plot_corpus(sys.argv[1] if len(sys.argv) > 1 else "docs/corpus.png")
