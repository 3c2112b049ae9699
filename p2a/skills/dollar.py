"""The $1 and $P stroke recognisers: template matchers to set beside the skill library.

Both are the classic nearest-template recognisers of hand-drawn gestures, written from the papers:

* **$1** — J. O. Wobbrock, A. D. Wilson and Y. Li, *Gestures without libraries, toolkits or
  training: a $1 recognizer for user interface prototypes*, UIST 2007. One path, resampled to
  N equidistant points, turned so that its indicative angle is 0, scaled to a reference
  square, centred; matched by the mean point-to-point (path) distance at the best rotation
  within ±45°, found by Golden Section Search to 2°.
* **$P** — R.-D. Vatavu, L. Anthony and J. O. Wobbrock, *Gestures as point clouds: a $P
  recognizer for user interface prototypes*, ICMI 2012. The strokes, resampled to N points
  together, scaled uniformly and centred, are a cloud of points: stroke order and direction do
  not matter. Matched by greedy cloud matching (weights 1 − i/n, ⌊n^(1−ε)⌋-spaced starts,
  ε = 0.5, both directions). Not rotation invariant, as published.

A gesture is one stroke, a ``(T, 2)`` array, or several, a list of ``(T_i, 2)`` arrays in
drawing order. $1 joins several strokes into one path in drawing order (the jump from one
stroke's end to the next stroke's start becomes part of the path); $P keeps them apart.
Distances are lower-is-better; a name may hold several templates and scores as its best.

    >>> t = np.linspace(0, 2 * np.pi, 200)
    >>> circle, wave = np.c_[np.cos(t), np.sin(t)], np.c_[t, np.sin(2 * t)]
    >>> one = DollarOne(); one.add("circle", circle); one.add("wave", wave)
    >>> result = one.classify(3.0 * wave[::2] + 7.0)          # moved, scaled, fewer samples
    >>> result.best, result.score_of_best > 0.95              # the paper's [0, 1] score
    ('wave', True)
    >>> p = DollarP(); p.add("x", [[[0, 0], [1, 1]], [[1, 0], [0, 1]]])
    >>> p.add("+", [[[0.5, 0], [0.5, 1]], [[0, 0.5], [1, 0.5]]])
    >>> p.classify([[[1, 1], [0, 0]], [[0, 1], [1, 0]]]).best  # the x drawn backwards
    'x'
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2a.validation import as_trajectory, counted, positive, positive_int

#: The golden ratio's conjugate, (√5 − 1) / 2: Golden Section Search keeps this part of its interval.
PHI = 0.5 * (np.sqrt(5.0) - 1.0)

#: $1's rotation search: ±45° at 2° precision (the paper's values).
SEARCH_HALF_RANGE = np.radians(45.0)
SEARCH_PRECISION = np.radians(2.0)

#: A stroke whose bounding box's short side is at most this part of its long side is taken as
#: one-dimensional and scaled uniformly ($N's rule, Anthony & Wobbrock, GI 2010).
ONE_D_RATIO = 0.30

#: $P's start spacing ⌊n^(1−ε)⌋ uses ε = 0.5 (the paper's value).
EPSILON = 0.5


@dataclass(frozen=True)
class DollarResult:
    """What a $1 or $P recogniser makes of a gesture: ``best``, the name of the closest
    template; ``scores``, each name's distance (its best template's; lower is better), closest
    first; ``score_of_best``, for $1 the paper's [0, 1] score of the best match
    (1 − d / (½·√2·size)), ``None`` for $P, whose paper defines no such score."""

    best: str
    scores: dict[str, float]
    score_of_best: float | None = None


# ------------------------------------------------------------------ gestures and resampling

def _is_stroke_list(gesture) -> bool:
    """Whether ``gesture`` is a sequence of strokes rather than one stroke's samples."""
    if isinstance(gesture, np.ndarray):
        return gesture.ndim == 3
    if not isinstance(gesture, (list, tuple)):
        return False
    try:
        return all(np.ndim(stroke) == 2 for stroke in gesture)
    except ValueError:                 # a ragged element: not a stroke, let the check name it
        return False


def as_strokes(gesture, name: str = "gesture") -> list[np.ndarray]:
    """``gesture`` as a list of float ``(T_i, 2)`` strokes: one ``(T, 2)`` array is one stroke,
    a list (or ``(S, T, 2)`` array) is several. Raises ``ValueError`` for no strokes, a
    wrong shape, a non-finite value or fewer than 2 samples in all."""
    if _is_stroke_list(gesture):
        if len(gesture) == 0:
            raise ValueError(f"{name} has no strokes")
        strokes = [as_trajectory(s, f"{name} stroke {i}", min_len=1, dim=2) for i, s in enumerate(gesture)]
    else:
        strokes = [as_trajectory(gesture, name, min_len=1, dim=2)]
    samples = sum(len(s) for s in strokes)
    if samples < 2:
        raise ValueError(f"{name} has {counted(samples, 'sample')}, at least 2 are needed")
    return strokes


def _moving_segments(strokes: list[np.ndarray], name: str):
    """Starts (m, 2), ends (m, 2), stroke ids (m,) and lengths (m,) of the segments within the
    strokes that move (none from one stroke to the next); raises if the strokes do not move."""
    starts = np.concatenate([s[:-1] for s in strokes])
    ends = np.concatenate([s[1:] for s in strokes])
    ids = np.concatenate([np.full(len(s) - 1, i) for i, s in enumerate(strokes)])
    lengths = np.linalg.norm(ends - starts, axis=1)
    total = float(lengths.sum())
    reach = max(1.0, max(float(np.abs(s).max()) for s in strokes))
    if not total > 1e-9 * reach:
        raise ValueError(f"{name} does not move (path length {total:.3g})")
    keep = lengths > 0
    return starts[keep], ends[keep], ids[keep], lengths[keep]


def resample_strokes(strokes: list[np.ndarray], n: int,
                     name: str = "gesture") -> tuple[np.ndarray, np.ndarray]:
    """``n`` points (n, 2) equally spaced along the strokes' length together, and the stroke
    each lies on (n,): the first point is the first moving sample, the last the last; the gap
    from one stroke to the next takes no length, and a stroke that does not move (a dot) takes
    no point.

    >>> pts, ids = resample_strokes([np.array([[0., 0], [2, 0]]), np.array([[0., 5], [2, 5]])], 5)
    >>> pts.tolist(), ids.tolist()
    ([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 5.0], [2.0, 5.0]], [0, 0, 0, 1, 1])
    """
    starts, ends, ids, lengths = _moving_segments(strokes, name)
    reached = np.cumsum(lengths)                      # arc length at each segment's end
    at = np.linspace(0.0, reached[-1], n)
    seg = np.minimum(np.searchsorted(reached, at, side="left"), len(reached) - 1)
    along = np.clip((at - (reached[seg] - lengths[seg])) / lengths[seg], 0.0, 1.0)
    return starts[seg] + along[:, None] * (ends[seg] - starts[seg]), ids[seg]


def resample(gesture, n: int, name: str = "gesture") -> np.ndarray:
    """``gesture`` as one path (its strokes joined in drawing order) resampled to ``n`` points
    (n, 2) equally spaced along it: $1's resampling.

    >>> resample(np.array([[0., 0], [3, 0], [3, 4]]), 8).tolist()[3:5]
    [[3.0, 0.0], [3.0, 1.0]]
    """
    path = np.concatenate(as_strokes(gesture, name))
    return resample_strokes([path], n, name)[0]


def _turned(points: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """``points`` (n, 2) turned about the origin by each of ``angles`` (k,): (k, n, 2)."""
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    x, y = points[:, 0], points[:, 1]
    return np.stack([c * x - s * y, s * x + c * y], axis=-1)


def _best_per_name(owners: list[str], distances: np.ndarray) -> dict[str, float]:
    """Each name's smallest distance over its templates, closest name first."""
    best: dict[str, float] = {}
    for name, d in zip(owners, distances.tolist()):
        best[name] = min(d, best.get(name, np.inf))
    return dict(sorted(best.items(), key=lambda item: item[1]))


def _template_name(name) -> str:
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"a template name must be a non-empty string, got {name!r}")
    return name


# ------------------------------------------------------------------ the shared template set

class _Recogniser:
    """Named templates, each normalised once when added; a subclass says how to normalise a
    gesture (:meth:`_normalise`) and how far a candidate is from every template (:meth:`_distances`)."""

    def __init__(self, points: int):
        self.points = positive_int(points, "points", minimum=2)
        self._owners: list[str] = []             # each template's name
        self._templates: list[np.ndarray] = []   # each template, normalised
        self._stacked: np.ndarray | None = None  # the templates as one (k, n, 2) array

    def __len__(self) -> int:
        """How many names the recogniser knows (a name may hold several templates)."""
        return len(self.names)

    @property
    def names(self) -> list[str]:
        """The names, in the order they were first added."""
        return list(dict.fromkeys(self._owners))

    @property
    def templates(self) -> int:
        """How many templates the recogniser holds, over all names."""
        return len(self._templates)

    def add(self, name: str, gesture) -> None:
        """Add ``gesture`` as a template of ``name`` (a name may hold several)."""
        name = _template_name(name)
        what = f"template {name!r}"
        self._templates.append(self._normalise(as_strokes(gesture, what), what))
        self._owners.append(name)
        self._stacked = None

    def normalise(self, gesture) -> np.ndarray:
        """``gesture`` as the recogniser compares it: (points, 2), resampled, scaled, centred."""
        return self._normalise(as_strokes(gesture), "gesture")

    def classify(self, gesture) -> DollarResult:
        """The names' distances to ``gesture`` and the closest name."""
        if not self._templates:
            raise ValueError(f"{type(self).__name__} holds no templates: add one before classify")
        candidate = self.normalise(gesture)
        if self._stacked is None:
            self._stacked = np.stack(self._templates)
        scores = _best_per_name(self._owners, self._distances(candidate, self._stacked))
        best = next(iter(scores))
        return DollarResult(best, scores, self._score(scores[best]))

    def _normalise(self, strokes: list[np.ndarray], name: str) -> np.ndarray:
        raise NotImplementedError

    def _distances(self, candidate: np.ndarray, templates: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _score(self, distance: float) -> float | None:
        return None


# ------------------------------------------------------------------ $1

def indicative_angle(points: np.ndarray) -> float:
    """The direction (rad) from the first point to the centroid, the paper's indicative angle
    (its pseudocode's atan2(c − p₀)); turning it to 0 puts the centroid straight right of the
    start."""
    dx, dy = points.mean(axis=0) - points[0]
    return float(np.arctan2(dy, dx))


def scale_to_square(points: np.ndarray, size: float) -> np.ndarray:
    """``points`` scaled so that their bounding box is ``size`` × ``size`` (non-uniformly, as
    in $1), or, for a near-one-dimensional stroke (short side ≤ :data:`ONE_D_RATIO` of the long
    side), uniformly so that the long side is ``size``: a straight line keeps its shape
    rather than blowing its width of almost nothing up to ``size``."""
    extent = points.max(axis=0) - points.min(axis=0)
    if extent.min() <= ONE_D_RATIO * extent.max():
        return points * (size / extent.max())
    return points * (size / extent)


def golden_section_distances(candidate: np.ndarray, templates: np.ndarray,
                             half_range: float = SEARCH_HALF_RANGE,
                             precision: float = SEARCH_PRECISION) -> np.ndarray:
    """(k,) each template's path distance to ``candidate`` (n, 2) at the best rotation of the
    candidate within ±``half_range``, by Golden Section Search to ``precision`` (rad); every
    template's search runs at once (each step shrinks every interval by :data:`PHI`)."""
    k = len(templates)
    low, high = np.full(k, -half_range), np.full(k, half_range)
    x1, x2 = PHI * low + (1 - PHI) * high, (1 - PHI) * low + PHI * high
    f1, f2 = _path_distances(candidate, templates, x1), _path_distances(candidate, templates, x2)
    width = 2 * half_range
    while width > precision:
        left = f1 < f2                               # the minimum lies in [low, x2]
        high, low = np.where(left, x2, high), np.where(left, low, x1)
        x1, x2 = (np.where(left, PHI * low + (1 - PHI) * high, x2),
                  np.where(left, x1, (1 - PHI) * low + PHI * high))
        probe = _path_distances(candidate, templates, np.where(left, x1, x2))
        f1, f2 = np.where(left, probe, f2), np.where(left, f1, probe)
        width *= PHI
    return np.minimum(f1, f2)


def _path_distances(candidate: np.ndarray, templates: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(k,) the mean point-to-point distance from ``candidate`` turned by ``angles[i]`` to
    ``templates[i]``."""
    return np.linalg.norm(_turned(candidate, angles) - templates, axis=-1).mean(axis=-1)


class DollarOne(_Recogniser):
    """The $1 unistroke recogniser (Wobbrock, Wilson & Li, UIST 2007).

    A gesture is resampled to ``points`` points equally spaced along its path (several strokes
    are joined in drawing order), turned so that its indicative angle is 0, scaled to a
    ``square_size`` square (uniformly if it is near one-dimensional: :func:`scale_to_square`)
    and centred. Its distance to a template is the mean point-to-point distance at the best
    rotation within ±45° (Golden Section Search to 2°). With ``rotation_invariant=False`` the
    turn and the search are skipped, as the paper suggests for gestures whose orientation
    matters (a "u" and an "n" are then different gestures).

    >>> t = np.linspace(0, np.pi, 50)
    >>> u = np.c_[-np.cos(t), -np.sin(t)]                      # a "u"; -u is an "n"
    >>> upright = DollarOne(rotation_invariant=False); upright.add("u", u); upright.add("n", -u)
    >>> upright.classify(2 * u + 1).best, upright.classify(-u + 3).best
    ('u', 'n')
    """

    def __init__(self, points: int = 64, rotation_invariant: bool = True, square_size: float = 250.0):
        super().__init__(points)
        if not isinstance(rotation_invariant, (bool, np.bool_)):
            raise ValueError(f"rotation_invariant must be True or False, got {rotation_invariant!r}")
        self.rotation_invariant = bool(rotation_invariant)
        self.square_size = positive(square_size, "square_size")

    def _normalise(self, strokes: list[np.ndarray], name: str) -> np.ndarray:
        pts = resample_strokes([np.concatenate(strokes)], self.points, name)[0]
        if self.rotation_invariant:
            pts = _turned(pts - pts.mean(axis=0), np.array([-indicative_angle(pts)]))[0]
        pts = scale_to_square(pts, self.square_size)
        return pts - pts.mean(axis=0)

    def _distances(self, candidate: np.ndarray, templates: np.ndarray) -> np.ndarray:
        if self.rotation_invariant:
            return golden_section_distances(candidate, templates)
        return np.linalg.norm(candidate - templates, axis=-1).mean(axis=-1)

    def _score(self, distance: float) -> float:
        """The paper's score: 1 − d / (½ · the reference square's diagonal)."""
        return float(1.0 - distance / (0.5 * np.sqrt(2.0) * self.square_size))


# ------------------------------------------------------------------ $P

def greedy_cloud_distances(candidate: np.ndarray, templates: np.ndarray,
                           epsilon: float = EPSILON) -> np.ndarray:
    """(k,) $P's distance from ``candidate`` (n, 2) to each template (k, n, 2): the least, over
    starts 0, s, 2s, … (s = ⌊n^(1−ε)⌋) and both directions (candidate → template and back), of
    the greedy matching's weighted sum: from the start on, each point in turn takes the nearest
    point of the other cloud not yet taken, its distance weighted by 1 − i/n (i: how many
    points went before it). Every template, start and direction runs at once; the loop is over
    the n points matched in turn."""
    n, k = len(candidate), len(templates)
    dx = candidate[None, :, None, 0] - templates[:, None, :, 0]
    dy = candidate[None, :, None, 1] - templates[:, None, :, 1]
    gaps = np.sqrt(dx * dx + dy * dy)                        # [t, i, j]: candidate i to template j
    both = np.concatenate([gaps, gaps.transpose(0, 2, 1)])   # rows: the cloud matched from
    starts = np.arange(0, n, max(int(np.floor(n ** (1.0 - epsilon))), 1))
    runs = np.arange(2 * k * len(starts))                    # (direction, template, start)
    taken = np.zeros((len(runs), n))                         # inf where a point is taken
    total = np.zeros(len(runs))
    for step in range(n):
        row = both[:, (starts + step) % n].reshape(len(runs), n) + taken
        nearest = row.argmin(axis=1)
        total += (1.0 - step / n) * row[runs, nearest]
        taken[runs, nearest] = np.inf
    return total.reshape(2, k, len(starts)).min(axis=(0, 2))


class DollarP(_Recogniser):
    """The $P point-cloud recogniser (Vatavu, Anthony & Wobbrock, ICMI 2012).

    A gesture's strokes are resampled together to ``points`` points (:func:`resample_strokes`;
    the stroke ids are kept), scaled uniformly by the bounding box's larger side and centred:
    a cloud in which stroke order and direction do not matter. Its distance to a template is
    the greedy cloud match (:func:`greedy_cloud_distances`). Not rotation invariant, as
    published; :attr:`DollarResult.score_of_best` is ``None``.

    >>> p = DollarP(); p.add("T", [[[0, 1], [1, 1]], [[0.5, 1], [0.5, 0]]])
    >>> p.add("L", [[[0, 1], [0, 0], [1, 0]]])
    >>> p.classify([[[0.5, 0], [0.5, 1]], [[1, 1], [0, 1]]]).best   # stem first, bar backwards
    'T'
    """

    def __init__(self, points: int = 32):
        super().__init__(points)

    def _normalise(self, strokes: list[np.ndarray], name: str) -> np.ndarray:
        pts = resample_strokes(strokes, self.points, name)[0]
        low = pts.min(axis=0)
        pts = (pts - low) / (pts.max(axis=0) - low).max()
        return pts - pts.mean(axis=0)

    def _distances(self, candidate: np.ndarray, templates: np.ndarray) -> np.ndarray:
        return greedy_cloud_distances(candidate, templates)
