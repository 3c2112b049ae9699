"""A deterministic corpus of 3-D demonstrations (space curves) for checking the core in 3-D.

The planar corpus (:mod:`p2a.datasets.corpus`) checks the core on shapes unlike the LASA set; this
module does the same for ``(T, 3)`` demonstrations: curves that wind around an axis, knot,
cross over themselves in depth, and planar strokes drawn on curved surfaces. Every shape
belongs to one of :data:`SPACE_KINDS`:

``space_curve``
    curves built in 3-D: a helix of three turns, a conical helix, the trefoil knot, the (2, 5)
    and (3, 4) torus knots, 3-D Lissajous curves with frequencies (1, 2, 3) and (3, 2, 5), a
    loxodrome (spherical spiral from near one pole to near the other), Viviani's curve, a
    baseball seam, a toroidal spiral ("slinky") and two seeded random cubic splines (an open
    one and a closed one, redrawn until they are well away from a plane and free of tight
    bends).
``on_cylinder``
    eight planar corpus shapes of different 2-D kinds wrapped onto a cylinder: the 2-D ``x``
    becomes arc length around the cylinder, ``y`` runs along its axis (a wrap of 90 degrees).
``on_sphere``
    eight other planar corpus shapes laid on a sphere by the inverse azimuthal-equidistant map
    (distances and directions from the centre of the shape are kept).
``on_saddle``
    eight planar shapes lifted onto the hyperbolic paraboloid ``z = (x^2 - y^2) / S``.
``on_bent_board``
    eight planar shapes lifted onto the bent board (parabolic cylinder) ``z = x^2 / S``.

The surface maps are :func:`onto_surface`; ``S`` is the longest side of the planar shape's
bounding box, so every map is scale-free. Before it is mapped, a planar shape taller than it is
wide is turned a quarter turn, so that its longest side runs along ``x``.

Sampling. A ``space_curve`` is first built exactly, as a dense polyline of 20 000 parameter
samples, then resampled **by 3-D arc length** with :func:`p2a.geometry.paths.arc_length_resample` to
150-300 samples (the count drawn from the name, as in :mod:`p2a.datasets.corpus`). A shape on a surface
is *not* resampled again: the already resampled samples of the 2-D corpus shape (150-300 of
them, equally spaced in the plane, every 2-D corner a sample) are mapped one by one, so every
sample lies exactly on the surface and keeps its 2-D sample position. The maps are smooth: the
cylinder keeps lengths, the sphere shortens a step by at most 20 %, the bent board lengthens
one by at most a factor of sqrt(2) and the saddle by at most sqrt(3) (at the corners of the
bounding box). The ratio of the longest to the shortest step stays below 1.1 for the space
curves and below 2 everywhere (at most 1.65 or so on the saddle).

Pose. Each shape is turned by its own random rotation in SO(3), scaled so the longest side of
its bounding box is between 0.10 and 0.20 m and placed with its box centre within 5 cm
(Euclidean) of the origin. The pose and sample count of a fixed shape depend only on its
name; ``seed`` changes only the seeded random shapes (``random_spline_00``,
``random_spline_01`` and the surface shapes made from the planar ``random_smooth`` and
``random_cornered`` shapes, whose 2-D source is drawn with the same seed).

Split. Within each kind, shapes alternate between the ``"dev"`` and ``"test"`` halves in corpus
order, so both halves hold every kind.

Shapes are :class:`p2a.datasets.corpus.CorpusShape` records whose ``points`` are ``(T, 3)`` and whose
``kind`` is one of :data:`SPACE_KINDS`.

Example:
    >>> from p2a.datasets.space_corpus import get_space_shape, space_corpus
    >>> shapes = space_corpus()
    >>> len(shapes) >= 40
    True
    >>> knot = get_space_shape("trefoil_knot")
    >>> knot.kind, knot.points.shape[1]
    ('space_curve', 3)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from functools import partial

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from p2a.datasets.corpus import (
    HALVES,
    CorpusShape,
    find_spec,
    get_shape,
    select_specs,
    shape_rngs,
    split_halves,
)
from p2a.geometry.paths import arc_length, arc_length_resample

__all__ = ["SPACE_KINDS", "SURFACES", "HALVES", "CorpusShape", "space_corpus", "space_corpus_names",
           "get_space_shape", "onto_surface", "plot_space_corpus"]

SPACE_KINDS: tuple[str, ...] = ("space_curve", "on_cylinder", "on_sphere", "on_saddle", "on_bent_board")
"""The kinds of shape in the 3-D corpus, in corpus order."""

SURFACES: tuple[str, ...] = ("cylinder", "sphere", "saddle", "bent_board")
"""The surfaces :func:`onto_surface` maps onto.

Let ``c = (cx, cy)`` be the centre and ``S`` the longest side of the bounding box of
``points2d``, and ``(x, y)`` a point relative to ``c``. Every surface touches the plane
``z = 0`` at ``c`` and bends towards ``+z`` (for ``curvature > 0``):

``"cylinder"``
    radius ``R = 2 S / (pi * curvature)``, axis the line ``{X = cx, Z = R}`` along ``y``;
    ``x`` is arc length around it (a shape ``S`` wide wraps ``curvature * 90`` degrees) and
    ``y`` is kept. The cylinder is developable: the map keeps lengths and angles.
``"sphere"``
    radius ``R = 2 S / (pi * curvature)``, centre ``(cx, cy, R)``; the inverse
    azimuthal-equidistant map from the tangent plane at ``c`` (the distance from ``c``
    becomes the great-circle distance, the direction from ``c`` is kept).
``"saddle"``
    ``Z = curvature * (x^2 - y^2) / S`` above the unchanged ``(X, Y)``.
``"bent_board"``
    ``Z = curvature * x^2 / S`` above the unchanged ``(X, Y)``.
"""

_DENSE = 20000           # parameter samples of a space curve before the arc-length resample
_SIZE = (0.10, 0.20)     # longest side of the bounding box, metres
_OFFSET = 0.05           # bounding-box centre within this distance of the origin, metres
_SAMPLES = (150, 300)

# --------------------------------------------------------------------------- surfaces


def _planar(points2d) -> np.ndarray:
    """``points2d`` as a float ``(T, 2)`` array, or a ValueError naming what is wrong."""
    p = np.asarray(points2d, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points2d must be a (T, 2) array, got shape {p.shape}")
    if len(p) < 2:
        raise ValueError(f"points2d needs at least 2 rows, got {len(p)}")
    if not np.isfinite(p).all():
        raise ValueError("points2d must be finite (it holds NaN or inf)")
    return p


def _wrap(u: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray]:
    """A distance ``u`` along a circle of curvature ``k`` from its lowest point, as the
    horizontal offset ``sin(k u) / k`` and height ``(1 - cos(k u)) / k`` (finite at ``k = 0``)."""
    across = u * np.sinc(k * u / np.pi)
    up = 0.5 * k * u ** 2 * np.sinc(k * u / (2 * np.pi)) ** 2
    return across, up


def _cylinder(x, y, size, curvature):
    k = curvature * (np.pi / 2) / size if size > 0 else 0.0
    across, up = _wrap(x, k)
    return np.column_stack([across, y, up])


def _sphere(x, y, size, curvature):
    k = curvature * (np.pi / 2) / size if size > 0 else 0.0
    rho = np.hypot(x, y)
    across, up = _wrap(rho, k)
    shrink = np.sinc(k * rho / np.pi)                 # across / rho, and 1 at the centre
    return np.column_stack([x * shrink, y * shrink, up])


def _saddle(x, y, size, curvature):
    c = curvature / size if size > 0 else 0.0
    return np.column_stack([x, y, c * (x ** 2 - y ** 2)])


def _bent_board(x, y, size, curvature):
    c = curvature / size if size > 0 else 0.0
    return np.column_stack([x, y, c * x ** 2])


_MAPS = {"cylinder": _cylinder, "sphere": _sphere, "saddle": _saddle, "bent_board": _bent_board}


def onto_surface(points2d, surface: str, curvature: float = 1.0, *, centre=None,
                 size: float | None = None) -> np.ndarray:
    """Map a planar polyline onto a curved surface, sample by sample (no resampling).

    Every surface touches the plane ``z = 0`` at the centre ``c`` of ``points2d``'s bounding box
    and bends towards ``+z`` for ``curvature > 0``; :data:`SURFACES` gives each map.

    The maps are smooth and deterministic, and scale-free: scaling and shifting the input in
    the plane scales and shifts the output. ``curvature = 0`` gives the flat plane, a negative
    one bends towards ``-z``; the cylinder and sphere stay one-to-one for
    ``|curvature| <= 2``. If all points coincide they are returned with ``Z = 0``.

    Args:
        points2d: ``(T, 2)`` finite planar polyline, ``T >= 2``.
        surface: one of :data:`SURFACES`.
        curvature: how strongly the surface bends (1.0: the default described above).
        centre, size: place the surface explicitly — ``c`` (2,) and ``S`` — instead of from
            this polyline's bounding box, so that several polylines (every demo of
            one shape) are drawn onto *the same* surface.

    Returns:
        ``(T, 3)`` float64 array: ``(X, Y, Z)`` of each input point, in the input's units.

    Raises:
        ValueError: if ``points2d`` is not ``(T, 2)``, has fewer than 2 rows or is not finite,
            if ``surface`` is unknown, or if ``curvature`` is not finite.

    >>> line = np.column_stack([np.linspace(0.0, 1.0, 5), np.zeros(5)])
    >>> on = onto_surface(line, "cylinder")
    >>> on.shape
    (5, 3)
    >>> radius = 2 / np.pi                        # S = 1
    >>> bool(np.allclose(np.hypot(on[:, 0] - 0.5, on[:, 2] - radius), radius))
    True
    >>> onto_surface(line, "saddle")[:, 2]        # (x - 0.5)^2 / 1
    array([0.25  , 0.0625, 0.    , 0.0625, 0.25  ])
    >>> onto_surface(np.zeros((4, 3)), "sphere")
    Traceback (most recent call last):
    ...
    ValueError: points2d must be a (T, 2) array, got shape (4, 3)
    """
    p = _planar(points2d)
    if surface not in _MAPS:
        raise ValueError(f"unknown surface {surface!r}; choose from {list(SURFACES)}")
    if not np.isfinite(curvature):
        raise ValueError(f"curvature must be finite, got {curvature!r}")
    lo, hi = p.min(axis=0), p.max(axis=0)
    centre = (lo + hi) / 2 if centre is None else np.asarray(centre, dtype=float).reshape(2)
    size = float((hi - lo).max()) if size is None else float(size)
    if not (np.all(np.isfinite(centre)) and np.isfinite(size) and size >= 0):
        raise ValueError(f"surface centre must be finite and size >= 0, got {centre}, {size}")
    x, y = (p - centre).T
    out = _MAPS[surface](x, y, size, float(curvature))
    return out + np.array([centre[0], centre[1], 0.0])


# --------------------------------------------------------------------------- the space curves
# A builder takes a random generator (used only by the seeded shapes) and returns one dense
# (N, 3) polyline.


def _curve(f: Callable[[np.ndarray], tuple], t0: float, t1: float) -> np.ndarray:
    """Dense polyline of the parametric space curve ``f(t) -> (x, y, z)`` on ``[t0, t1]``."""
    t = np.linspace(t0, t1, _DENSE)
    return np.column_stack([np.broadcast_to(c, t.shape) for c in f(t)])


def _torus_knot(p: int, q: int, tube: float, t0: float) -> np.ndarray:
    """The (p, q) torus knot: ``p`` times around the z axis, ``q`` times around the tube."""
    def f(t):
        r = 2.0 + tube * np.cos(q * t)
        return r * np.cos(p * t), r * np.sin(p * t), tube * np.sin(q * t)
    return _curve(f, t0, t0 + 2 * np.pi)


def _loxodrome(turns: float = 3.0, latitude: float = 1.35) -> np.ndarray:
    """Rhumb line on the unit sphere from latitude ``-latitude`` to ``+latitude`` (rad)."""
    k = turns * 2 * np.pi / (2 * np.arcsinh(np.tan(latitude)))

    def f(phi):
        lon = k * np.arcsinh(np.tan(phi))
        return np.cos(phi) * np.cos(lon), np.cos(phi) * np.sin(lon), np.sin(phi)
    return _curve(f, -latitude, latitude)


def _baseball(b: float = 0.3, t0: float = 0.5) -> np.ndarray:
    """The baseball (tennis-ball) seam: lies on the sphere of radius ``a + b = 1``."""
    a = 1.0 - b
    return _curve(lambda t: (a * np.cos(t) + b * np.cos(3 * t), a * np.sin(t) - b * np.sin(3 * t),
                             2 * np.sqrt(a * b) * np.sin(2 * t)), t0, t0 + 2 * np.pi)


def _flatness(points: np.ndarray) -> float:
    """Smallest over largest singular value of the centred points (0: planar or straight)."""
    sv = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return float(sv[-1] / sv[0])


def _random_spline(g: np.random.Generator, closed: bool) -> np.ndarray:
    """A cubic spline (chord-length parameter) through 6-9 random points, redrawn until the
    points are well away from a plane and the spline has no tight bend; ``closed``: periodic
    through points around a loop."""
    while True:
        n = int(g.integers(6, 10))
        if closed:
            a = 2 * np.pi * np.arange(n) / n
            pts = np.column_stack([np.cos(a), np.sin(a), np.zeros(n)]) * g.uniform(0.6, 1.0, (n, 1))
            pts[:, 2] = g.uniform(-0.6, 0.6, n)
        else:
            steps = g.normal(size=(n - 1, 3))
            steps *= g.uniform(0.6, 1.4, (n - 1, 1)) / np.linalg.norm(steps, axis=1, keepdims=True)
            pts = np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])
        if closed:
            pts = np.vstack([pts, pts[:1]])
        u = arc_length(pts)
        spline = CubicSpline(u, pts, bc_type="periodic" if closed else "not-a-knot")
        dense = spline(np.linspace(0.0, u[-1], _DENSE))
        if _flatness(pts) > 0.2 and _max_turn(spline, u[-1], _SAMPLES[0]) < 0.5:
            return dense


def _max_turn(spline: CubicSpline, end: float, samples: int) -> float:
    """Largest angle (rad) the spline turns through within one of ``samples - 1`` equal steps of
    its length: the largest curvature times the step (keeps chords close to the arcs)."""
    u = np.linspace(0.0, end, _DENSE)
    d1, d2 = spline(u, 1), spline(u, 2)
    speed = np.linalg.norm(d1, axis=1)
    curvature = np.linalg.norm(np.cross(d1, d2), axis=1) / speed ** 3
    length = np.sum(speed[:-1] * np.diff(u))
    return float(curvature.max() * length / (samples - 1))


cos, sin, _P = np.cos, np.sin, np.pi

_CURVES: list[tuple[str, Callable[[np.random.Generator], np.ndarray]]] = [
    ("helix", lambda g: _curve(lambda t: (cos(t), sin(t), 0.35 * t / (2 * _P)), 0.4, 0.4 + 6 * _P)),
    ("conical_helix",                                       # four turns, radius 0.25 -> 1
     lambda g: _curve(lambda u: ((0.25 + 0.75 * u) * cos(8 * _P * u), (0.25 + 0.75 * u) * sin(8 * _P * u),
                                 1.2 * u), 0.0, 1.0)),
    ("trefoil_knot",
     lambda g: _curve(lambda t: (sin(t) + 2 * sin(2 * t), cos(t) - 2 * cos(2 * t), -sin(3 * t)), 0.3,
                      0.3 + 2 * _P)),
    ("torus_knot_2_5", lambda g: _torus_knot(2, 5, 1.0, 0.2)),
    ("torus_knot_3_4", lambda g: _torus_knot(3, 4, 0.8, 0.0)),
    ("lissajous_1_2_3",
     lambda g: _curve(lambda t: (sin(t), sin(2 * t + 0.5), sin(3 * t + 1.1)), 0.0, 2 * _P)),
    ("lissajous_3_2_5",
     lambda g: _curve(lambda t: (sin(3 * t), sin(2 * t + 0.4), sin(5 * t + 0.9)), 0.1, 0.1 + 2 * _P)),
    ("loxodrome", lambda g: _loxodrome()),
    ("viviani",                                             # a sphere cut by a cylinder through its centre
     lambda g: _curve(lambda t: (1 + cos(t), sin(t), 2 * sin(t / 2)), 0.5 - 2 * _P, 0.5 + 2 * _P)),
    ("baseball_seam", lambda g: _baseball()),
    ("toroidal_spiral", lambda g: _torus_knot(1, 9, 0.5, 0.0)),
    ("random_spline_00", lambda g: _random_spline(g, closed=False)),
    ("random_spline_01", lambda g: _random_spline(g, closed=True)),
]

# Planar corpus shapes put on each surface: a closed curve, a cornered one, a cursive loop, a
# spiral, a figure-eight, another self-approaching or cornered one and two seeded random ones.
# The random smooth ones are the closed blobs (an open random walk can be a thin strip, which
# stays nearly flat on any surface); the sphere gets two random cornered ones instead, since a
# round blob on a sphere is close to a small circle, which is planar.
_ON: dict[str, tuple[str, ...]] = {
    "cylinder": ("ellipse", "star5", "loop_e", "archimedean_out", "lemniscate_bernoulli", "pretzel",
                 "random_smooth_01", "random_cornered_01"),
    "sphere": ("heart", "pentagram", "loop_l", "fermat", "lissajous_3_2", "alpha_loop",
               "random_cornered_02", "random_cornered_07"),
    "saddle": ("flower", "letter_W", "open_knot", "log_out", "quadrifolium", "deltoid",
               "random_smooth_03", "random_cornered_03"),
    "bent_board": ("circle", "letter_Z", "near_miss_loop", "archimedean_in", "trefoil_rose", "lissajous_skew",
                   "random_smooth_05", "random_cornered_04"),
}


def _lay_flat(points: np.ndarray) -> np.ndarray:
    """Turn a planar shape taller than wide a quarter turn, so its longest side runs along x."""
    width, height = np.ptp(points, axis=0)
    return points if width >= height else np.column_stack([points[:, 1], -points[:, 0]])


def _on_surface(name2d: str, surface: str, seed: int) -> np.ndarray:
    """The planar corpus shape ``name2d`` (its own samples) mapped onto ``surface``."""
    return onto_surface(_lay_flat(get_shape(name2d, seed).points), surface)


def _specs() -> list[tuple[str, str, Callable, bool]]:
    """(name, kind, make, seeded) in corpus order; ``make(rng)`` gives a dense space curve,
    ``make(seed)`` the final samples of a surface shape."""
    specs = [(name, "space_curve", build, name.startswith("random")) for name, build in _CURVES]
    for surface, names in _ON.items():
        specs += [(f"{surface}_{n}", f"on_{surface}", partial(_on_surface, n, surface),
                   n.startswith("random")) for n in names]
    return specs


_SPECS = _specs()
_HALF = split_halves(_SPECS, SPACE_KINDS)


# --------------------------------------------------------------------------- sampling and pose


def _pose(points: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Turn by a random rotation, scale to a random bounding-box size, centre near the origin."""
    turn = Rotation.random(random_state=rng).as_matrix()
    p = (points - points.mean(axis=0)) @ turn.T
    lo, hi = p.min(axis=0), p.max(axis=0)
    p = (p - (lo + hi) / 2) * (rng.uniform(*_SIZE) / (hi - lo).max())
    direction = rng.normal(size=3)
    offset = direction / np.linalg.norm(direction) * _OFFSET * rng.uniform() ** (1 / 3)
    return p + offset


def _build(spec, seed: int) -> CorpusShape:
    name, kind, make, seeded = spec
    shape_rng, pose_rng = shape_rngs(name, seed, seeded)
    if kind == "space_curve":
        n = int(pose_rng.integers(*_SAMPLES, endpoint=True))
        points = arc_length_resample(make(shape_rng), n)
    else:
        points = make(seed)
    points = _pose(points, pose_rng)
    return CorpusShape(name, kind, _HALF[name], np.ascontiguousarray(points, dtype=np.float64))


# --------------------------------------------------------------------------- public API


def _select(kinds, half) -> list:
    return select_specs(_SPECS, _HALF, SPACE_KINDS, kinds, half)


def space_corpus(seed: int = 0, kinds: str | Iterable[str] | None = None,
                 half: str | None = None) -> list[CorpusShape]:
    """The 3-D corpus shapes, in corpus order (grouped by kind, in :data:`SPACE_KINDS` order).

    Args:
        seed: seed of the random shapes; the same seed always gives identical arrays.
        kinds: a kind or kinds to keep (default: all of :data:`SPACE_KINDS`).
        half: ``"dev"`` or ``"test"`` to keep one half of the split (default: both).

    Returns:
        A list of :class:`p2a.datasets.corpus.CorpusShape`, each ``points`` of shape ``(T, 3)``.

    >>> on_sphere = space_corpus(kinds="on_sphere", half="test")
    >>> {s.kind for s in on_sphere}, {s.half for s in on_sphere}
    ({'on_sphere'}, {'test'})
    >>> all(s.points.shape[1] == 3 for s in space_corpus(kinds=["space_curve"]))
    True
    """
    return [_build(s, seed) for s in _select(kinds, half)]


def space_corpus_names(kinds: str | Iterable[str] | None = None, half: str | None = None) -> list[str]:
    """Names of the 3-D corpus shapes (same order and filters as :func:`space_corpus`), built cheaply.

    >>> space_corpus_names(kinds="space_curve")[:3]
    ['helix', 'conical_helix', 'trefoil_knot']
    >>> space_corpus_names(kinds="on_cylinder", half="dev")[:2]
    ['cylinder_ellipse', 'cylinder_loop_e']
    """
    return [s[0] for s in _select(kinds, half)]


def get_space_shape(name: str, seed: int = 0) -> CorpusShape:
    """The 3-D corpus shape called ``name`` (``seed`` as in :func:`space_corpus`).

    Raises:
        ValueError: naming ``name`` if there is no such shape.

    >>> get_space_shape("sphere_heart").points.shape[1]
    3
    >>> get_space_shape("nope")
    Traceback (most recent call last):
    ...
    ValueError: unknown space corpus shape 'nope'; see p2a.datasets.space_corpus.space_corpus_names()
    """
    spec = find_spec(_SPECS, name, "space corpus shape", "p2a.datasets.space_corpus.space_corpus_names")
    return _build(spec, seed)


def plot_space_corpus(path, seed: int = 0, columns: int = 9,
                      kinds: str | Iterable[str] | None = None) -> None:
    """Save a small-multiples 3-D figure of the shapes (name, kind, half and ``T``; start marked).

    Each ``(T, 3)`` shape gets its own equal-aspect 3-D panel; ``kinds`` filters as in
    :func:`space_corpus`. Imports matplotlib (Agg) only when called:
    ``python -m p2a.datasets.space_corpus docs/space_corpus.png``.

    >>> import os, tempfile
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     plot_space_corpus(os.path.join(folder, "curves.png"), kinds="space_curve")
    ...     os.path.getsize(os.path.join(folder, "curves.png")) > 0
    True
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shapes = space_corpus(seed, kinds)
    rows = -(-len(shapes) // columns)
    fig = plt.figure(figsize=(1.9 * columns, 2.0 * rows))
    colours = dict(zip(SPACE_KINDS, plt.get_cmap("tab10").colors))
    for i, s in enumerate(shapes):
        ax = fig.add_subplot(rows, columns, i + 1, projection="3d")
        ax.plot(*s.points.T, "-", lw=0.9, color=colours[s.kind])
        ax.plot(*s.points[:1].T, "o", ms=3, color="k")
        centre, half_side = (s.points.max(0) + s.points.min(0)) / 2, np.ptp(s.points, axis=0).max() / 2
        for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
            setter(c - half_side, c + half_side)
        ax.set_box_aspect((1, 1, 1))
        ax.set_axis_off()
        ax.set_title(f"{s.name}\n{s.kind} · {s.half} · {len(s.points)}", fontsize=6.5)
    fig.suptitle(f"p2a space corpus (seed {seed}): {len(shapes)} shapes; black dot = start", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    import sys

    plot_space_corpus(sys.argv[1] if len(sys.argv) > 1 else "docs/space_corpus.png")
