"""Compound demonstrations: words with repeated letters, sequences of shapes, long skills.

A whiteboard robot's first job is writing, and writing repeats itself: the two l's of
"hello", a sequence of shapes that crosses itself, a stroke that passes its own end point long
before it ends. Every demo here is 2 000 to 20 000 samples, one stroke, built
deterministically from packaged data (matplotlib's fonts, :mod:`p2a.datasets.corpus` and
:mod:`p2a.datasets.space_corpus` shapes). The families (each a ``kind``, see :data:`COMPOUND_KINDS`):

``word``
    a word with repeated letters in one of matplotlib's bundled DejaVu fonts (sans, serif,
    mono; regular, bold, oblique): every glyph outline in reading order, each contour from
    its lowest-left point around and back, joined to the next by a straight connector — so
    the demo passes the start of every contour twice, and its end point (the last contour's
    start) before the end.
``sequence``
    planar corpus shapes drawn one after another, each starting 1 cm on from the previous
    one's end; and the same in space with :mod:`p2a.datasets.space_corpus` curves (3-D).
``passes``
    strokes that pass through their own end or start point before the end: a ring of shapes
    that comes back to its start, a tour out and back through the end point, a rosette of
    loops through one centre.
``scaled_repeat``
    one shape repeated at different sizes (×1, ×0.5, ×2, ×0.7, ...), planar and in space.
``long``
    a sentence of words (10 000 samples) and a long sequence of shapes (20 000 samples).

Within each family demos alternate between the ``"dev"`` and ``"test"`` halves. Every demo
is sampled by arc length (a pen at constant speed) and posed like :mod:`p2a.datasets.corpus` does.

>>> names = compound_names()
>>> len(names) >= 30
True
>>> word = get_compound("word_hello_sans")
>>> word.kind, word.points.shape[1], len(word.points) >= 2000
('word', 2, True)
"""

from __future__ import annotations

import functools
import zlib
from collections.abc import Callable, Iterable

import numpy as np
from scipy.spatial.transform import Rotation

from p2a.datasets.corpus import CorpusShape, find_spec, get_shape, select_specs, split_halves
from p2a.datasets.demos import resample
from p2a.datasets.space_corpus import get_space_shape
from p2a.drawing import Drawing
from p2a.geometry.paths import arc_length_resample
from p2a.geometry.similarity import rotation
from p2a.validation import positive

__all__ = ["COMPOUND_KINDS", "PEN_LIFT_WORDS", "compound_corpus", "compound_names", "get_compound",
           "word_drawing", "word_outline"]

COMPOUND_KINDS: tuple[str, ...] = ("word", "sequence", "passes", "scaled_repeat", "long")
"""The families of the compound corpus, in corpus order."""

_FONTS = {  # name -> matplotlib FontProperties keywords (DejaVu ships with matplotlib)
    "sans": {"family": "DejaVu Sans"},
    "serif": {"family": "DejaVu Serif"},
    "mono": {"family": "DejaVu Sans Mono"},
    "bold": {"family": "DejaVu Sans", "weight": "bold"},
    "oblique": {"family": "DejaVu Sans", "style": "oblique"},
    "serif_bold": {"family": "DejaVu Serif", "weight": "bold"},
}
_GAP = 0.01            # metres between one shape's end and the next one's start

PEN_LIFT_WORDS: tuple[str, ...] = ("i", "j", "it", "ti", "xi", "hi", "lit", "jet", "mix", "join", "tide")
"""Short words for :func:`word_drawing` whose pen lifts matter: i- and j-dots (a short stroke
after the stem), letters of several contours (the hole of an e, an o, a d)."""

PEN_SPEED = 0.04       # m/s: a :func:`word_drawing`'s pen, as fast as the bundled demos' pens
LIFT_TIME = 0.2        # s: a pen-up gap's lift and set-down, besides the travel


# --------------------------------------------------------------------------- words


@functools.lru_cache(maxsize=64)
def _outline(text: str, font: str) -> tuple[np.ndarray, ...]:
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextPath

    path = TextPath((0.0, 0.0), text, size=1.0, prop=FontProperties(**_FONTS[font]))
    contours = [np.asarray(c, dtype=float) for c in path.to_polygons(closed_only=True)]
    contours = [c for c in contours if len(c) > 3]
    # reading order: by each contour's leftmost x (a letter's outer contour before its hole)
    contours.sort(key=lambda c: (round(float(c[:, 0].min()), 3), -float(np.ptp(c[:, 1]))))
    out = []
    for c in contours:
        ring = c[:-1] if np.allclose(c[0], c[-1]) else c
        i = int(np.argmin(ring[:, 0] + ring[:, 1]))       # the lowest-left point starts it
        out.append(np.vstack([ring[i:], ring[:i + 1]]))
    return tuple(out)


def word_outline(text: str, font: str = "sans") -> np.ndarray:
    """The glyph outlines of ``text`` as one stroke (N, 2), in units of the font size: every
    contour closed on its lowest-left point, in reading order, joined by straight connectors.

    >>> stroke = word_outline("ll")
    >>> stroke.shape[1], bool(np.allclose(stroke[0], stroke[len(word_outline("l")) - 1]))
    (2, True)
    """
    _check_font(font)
    return np.vstack(_outline(text, font))


def _check_font(font) -> None:
    if font not in _FONTS:
        raise ValueError(f"unknown font {font!r}; choose from {sorted(_FONTS)}")


def word_drawing(text: str, font: str = "sans", *, size: float | None = None,
                 pen_speed: float = PEN_SPEED, rate: float = 20.0) -> Drawing:
    """``text`` written in ``font`` with real pen lifts: one stroke per glyph contour.

    Each contour of the outline (:func:`word_outline`: reading order, an i's stem before its
    dot, a letter's outer contour before its hole) is a stroke from its lowest-left point
    around and back, sampled at ``rate`` as a pen at ``pen_speed`` (m/s) gives it
    (:func:`~p2a.datasets.demos.resample`); an i-dot is a short stroke. The word is scaled
    so the longest side of its box is ``size`` (default ``0.05 * len(text)`` m, as the corpus
    words are) and centred on the origin. Between two strokes the pen is up
    :data:`LIFT_TIME` plus the travel from one's end to the next one's start at twice
    ``pen_speed``, in seconds, to the millisecond.

    Returns:
        a :class:`~p2a.drawing.Drawing` of ``(T_i, 2)`` strokes in metres.

    >>> d = word_drawing("it")                  # the i's stem, its dot, the t
    >>> d
    Drawing(3 strokes of [85, 28, 157] samples, d=2)
    >>> d.gaps                                  # seconds with the pen up
    (1.263, 1.326)
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"text must be a string with something to write, got {text!r}")
    _check_font(font)
    contours = _outline(text, font)
    if not contours:
        raise ValueError(f"{text!r} has no glyph outline to draw in font {font!r}")
    pen_speed, rate = positive(pen_speed, "pen_speed"), positive(rate, "rate")
    target = 0.05 * len(text) if size is None else positive(size, "size")
    allpts = np.vstack(contours)
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    scale = target / float((hi - lo).max())
    placed = [(c - (lo + hi) / 2) * scale for c in contours]
    strokes = [resample(c, pen_speed=pen_speed, dt=1.0 / rate) for c in placed]
    gaps = [round(LIFT_TIME + float(np.linalg.norm(b[0] - a[-1])) / (2 * pen_speed), 3)
            for a, b in zip(strokes, strokes[1:])]
    return Drawing(strokes, gaps)


def _word(text: str, font: str, n: int) -> Callable:
    return lambda rng: _posed(arc_length_resample(word_outline(text, font), n), rng, size=0.05 * len(text))


# --------------------------------------------------------------------------- sequences


def _chain(parts: list[np.ndarray], rng: np.random.Generator, gap: float = _GAP) -> np.ndarray:
    """``parts`` (dense curves, metres) drawn one after another: each turned at random about
    its own start and started ``gap`` on from the previous end, in the previous end's heading."""
    out, end, heading = [], None, None
    for p in parts:
        p = p - p[0]
        dim = p.shape[1]
        turn = (rotation(rng.uniform(0, 2 * np.pi)) if dim == 2
                else Rotation.random(random_state=rng).as_matrix())
        p = p @ turn.T
        if end is not None:
            p = p + end + gap * heading
            out.append(np.linspace(end, p[0], 8)[1:-1])     # the pen's straight move on
        out.append(p)
        end = p[-1]
        step = p[-1] - p[-2]
        heading = step / (np.linalg.norm(step) or 1.0)
    return np.vstack(out)


def _sequence(names: tuple[str, ...], n: int, space: bool = False, scales=None) -> Callable:
    def make(rng):
        get = get_space_shape if space else get_shape
        scales_ = scales or [1.0] * len(names)
        parts = [get(name).points * s for name, s in zip(names, scales_)]
        return _posed(arc_length_resample(_chain(parts, rng), n), rng)
    return make


def _ring(names: tuple[str, ...], n: int) -> Callable:
    """Shapes placed around a circle, each drawn from the circle's start outwards and back to
    it through straight moves: a tour that passes through its own start between shapes."""
    def make(rng):
        pieces, centre = [], np.zeros(2)
        for k, name in enumerate(names):
            p = get_shape(name).points
            angle = 2 * np.pi * k / len(names)
            p = (p - p[0]) @ rotation(angle).T
            out = centre + 0.12 * np.array([np.cos(angle), np.sin(angle)])
            pieces += [np.linspace(centre, out, 30), out + p, np.linspace(out + p[-1], centre, 30)]
        return _posed(arc_length_resample(np.vstack(pieces), n), rng)
    return make


def _out_and_back(names: tuple[str, ...], n: int) -> Callable:
    """A sequence of shapes that comes back through its final end point half-way: the second
    half retraces a different route to finish where it passed before."""
    def make(rng):
        first = _chain([get_shape(m).points for m in names[: len(names) // 2]], rng)
        second = _chain([get_shape(m).points for m in names[len(names) // 2:]], rng)
        end = first[len(first) // 2]                          # the demo will end here
        second = second - second[-1] + end
        bridge = np.linspace(first[-1], second[0], 40)
        return _posed(arc_length_resample(np.vstack([first, bridge, second]), n), rng)
    return make


def _rosette(loops: int, n: int) -> Callable:
    """``loops`` petals of a rose through one centre, then a tail: the start point is passed
    ``loops`` times before the end."""
    def make(rng):
        t = np.linspace(0, np.pi, 4000)
        petal = np.c_[np.sin(2 * t) * np.cos(t), np.sin(2 * t) * np.sin(t)] * 0.06
        parts = [petal @ rotation(2 * np.pi * k / loops + 0.3 * k).T * (1 + 0.15 * (k % 3))
                 for k in range(loops)]
        tail = np.c_[np.linspace(0, 0.08, 300), 0.01 * np.sin(np.linspace(0, 6, 300))]
        return _posed(arc_length_resample(np.vstack(parts + [tail]), n), rng)
    return make


def _posed(points: np.ndarray, rng: np.random.Generator, size: float | None = None) -> np.ndarray:
    """Turned, scaled to ``size`` (bounding box; None: a random 0.2–0.6 m) and placed near the
    origin, like the other corpora."""
    p = points - points.mean(axis=0)
    if p.shape[1] == 2:
        p = p @ rotation(rng.uniform(-0.3, 0.3)).T
    lo, hi = p.min(axis=0), p.max(axis=0)
    target = size if size is not None else rng.uniform(0.2, 0.6)
    p = (p - (lo + hi) / 2) * (target / (hi - lo).max())
    return p + rng.uniform(-0.05, 0.05, p.shape[1])


# --------------------------------------------------------------------------- the corpus

_PLANAR = ("heart", "star5", "archimedean_out", "lemniscate_bernoulli", "triangle", "loop_e", "cardioid",
           "letter_W", "hairpin", "astroid", "rounded_square", "meander")
_SPACE = ("helix", "trefoil_knot", "viviani", "torus_knot_2_5", "conical_helix", "baseball_seam")


def _specs() -> list[tuple[str, str, Callable]]:
    words = [("hello", "sans", 2000), ("banana", "serif", 2400), ("letter", "mono", 2200),
             ("committee", "bold", 3000), ("mississippi", "oblique", 3200), ("coffee", "serif_bold", 2400),
             ("balloon", "sans", 2600), ("little", "serif", 2200), ("bookkeeper", "mono", 3600),
             ("parallel", "oblique", 3000), ("success", "bold", 2600), ("minimum", "serif", 2800),
             ("assess", "mono", 2400)]
    specs = [(f"word_{w}_{f}", "word", _word(w, f, n)) for w, f, n in words]
    specs += [
        ("sequence_five", "sequence", _sequence(_PLANAR[:5], 2000)),
        ("sequence_eight", "sequence", _sequence(_PLANAR[4:12], 4000)),
        ("sequence_twelve", "sequence", _sequence(_PLANAR, 6000)),
        ("sequence_twenty", "sequence", _sequence(_PLANAR + _PLANAR[:8], 10000)),
        ("sequence_space_four", "sequence", _sequence(_SPACE[:4], 3000, space=True)),
        ("sequence_space_six", "sequence", _sequence(_SPACE, 5000, space=True)),
        ("passes_ring_four", "passes", _ring(_PLANAR[:4], 3000)),
        ("passes_out_and_back", "passes", _out_and_back(_PLANAR[2:8], 3000)),
        ("passes_rosette_five", "passes", _rosette(5, 2500)),
        ("passes_ring_six", "passes", _ring(_PLANAR[6:12], 4000)),
        ("passes_rosette_eight", "passes", _rosette(8, 3500)),
        ("scaled_hearts", "scaled_repeat", _sequence(("heart",) * 4, 2400, scales=(1.0, 0.5, 2.0, 0.7))),
        ("scaled_stars", "scaled_repeat", _sequence(("star5",) * 4, 2400, scales=(0.6, 1.5, 1.0, 0.4))),
        ("scaled_loops", "scaled_repeat", _sequence(("loop_e",) * 5, 2600, scales=(1.0, 2.0, 0.5, 1.0, 1.5))),
        ("scaled_space_knots", "scaled_repeat", _sequence(("trefoil_knot",) * 3, 3000, space=True,
                                                          scales=(1.0, 0.5, 1.6))),
        ("scaled_space_helices", "scaled_repeat", _sequence(("helix",) * 4, 3200, space=True,
                                                            scales=(0.5, 1.0, 1.5, 0.8))),
        ("long_sentence", "long", _words_line(("hello", "little", "balloon"), "serif", 10000)),
        ("long_sequence", "long", _sequence(_PLANAR * 3, 20000)),
    ]
    return specs


def _words_line(words: tuple[str, ...], font: str, n: int) -> Callable:
    return _word(" ".join(words), font, n)


_SPECS = _specs()
_HALF = split_halves(_SPECS, COMPOUND_KINDS)


def _build(spec) -> CorpusShape:
    name, kind, make = spec
    rng = np.random.default_rng([zlib.crc32(name.encode())])
    return CorpusShape(name, kind, _HALF[name], np.ascontiguousarray(make(rng), dtype=np.float64))


def _select(kinds, half) -> list:
    return select_specs(_SPECS, _HALF, COMPOUND_KINDS, kinds, half)


def compound_corpus(kinds: str | Iterable[str] | None = None, half: str | None = None) -> list[CorpusShape]:
    """The compound demos (:class:`p2a.datasets.corpus.CorpusShape`, ``points`` (T, 2) or (T, 3)) of
    ``kinds`` (default: all of :data:`COMPOUND_KINDS`) in ``half`` (``"dev"``, ``"test"``, None:
    both), in corpus order. Deterministic: no seed.

    >>> [len(s.points) for s in compound_corpus(kinds="long")]
    [10000, 20000]
    """
    return [_build(s) for s in _select(kinds, half)]


def compound_names(kinds: str | Iterable[str] | None = None, half: str | None = None) -> list[str]:
    """Names of the compound demos (same order and filters as :func:`compound_corpus`)."""
    return [s[0] for s in _select(kinds, half)]


def get_compound(name: str) -> CorpusShape:
    """The compound demo called ``name``; ``ValueError`` naming it if there is none."""
    return _build(find_spec(_SPECS, name, "compound demo", "p2a.datasets.compound_corpus.compound_names"))
