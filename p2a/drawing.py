"""A drawing of several strokes: the pen lifts between them (handwriting, characters, words).

A :class:`Drawing` is an ordered tuple of strokes, each a ``(T_i, d)`` array at the model's
rate, with the pen-up time between consecutive strokes where it is known. A single array is
a one-stroke drawing everywhere in p2a (:func:`as_drawing`), and a one-stroke drawing is
handled exactly as that array.
"""

from __future__ import annotations

import numpy as np

from p2a.geometry.similarity import Similarity
from p2a.validation import as_trajectory, counted, plain_number, positive


def _stroke_lengths(strokes) -> np.ndarray:
    return np.array([float(np.linalg.norm(np.diff(s, axis=0), axis=1).sum()) for s in strokes])


class Drawing:
    """Strokes in drawing order, each ``(T_i, d)`` (d = 2 or 3, all alike), with the pen-up
    gaps between them: ``gaps[i]`` is the time in seconds from the end of stroke i to the
    start of stroke i + 1 (None where unknown). ``lifted`` says, of a prompt, that the pen
    has been lifted after its last stroke (the stroke is finished); False (the default): the
    pen is still down and the last stroke may go on. A demonstration is always finished.

    >>> import numpy as np
    >>> bar = np.c_[np.linspace(0, 1, 11), np.zeros(11)]
    >>> dot = np.array([[0.5, 0.3], [0.5, 0.31]])
    >>> d = Drawing([bar, dot], gaps=[0.4])
    >>> d.n_strokes, d.dim, len(d), d.gaps
    (2, 2, 13, (0.4,))
    >>> [len(s) for s in d.cut(0.5).strokes]     # half its arc length: inside the bar
    [7]
    >>> d.cut(1 / 1.01).lifted                    # exactly the bar: the pen is up
    True
    >>> d.moved(Similarity(2.0, 0.0, [1.0, 0.0])).strokes[1][0].tolist()
    [2.0, 0.6]
    """

    __slots__ = ("strokes", "gaps", "lifted")

    def __init__(self, strokes, gaps=None, lifted: bool = False):
        if isinstance(strokes, Drawing):
            strokes, gaps = strokes.strokes, strokes.gaps if gaps is None else gaps
        if not isinstance(lifted, (bool, np.bool_)):
            raise ValueError(f"lifted must be True or False, got {lifted!r}")
        if isinstance(strokes, np.ndarray) or hasattr(strokes, "detach") or not hasattr(strokes, "__len__"):
            raise ValueError("a Drawing takes a list of strokes, each a (T, d) array; "
                             "wrap a single stroke as Drawing([stroke])")
        if len(strokes) == 0:
            raise ValueError("a Drawing needs at least one stroke")
        checked = []
        for i, s in enumerate(strokes):
            arr = as_trajectory(s, f"stroke {i + 1}", min_len=1,
                                dim=checked[0].shape[1] if checked else None)
            arr.setflags(write=False)
            checked.append(arr)
        n = len(checked)
        if gaps is None:
            gaps = (None,) * (n - 1)
        gaps = tuple(gaps)
        if len(gaps) != n - 1:
            raise ValueError(f"{counted(n, 'stroke')} need {n - 1} pen-up gaps, got {len(gaps)}")
        gaps = tuple(None if g is None else _gap(g, i) for i, g in enumerate(gaps))
        object.__setattr__(self, "strokes", tuple(checked))
        object.__setattr__(self, "gaps", gaps)
        object.__setattr__(self, "lifted", bool(lifted))

    def __setattr__(self, name, value):
        raise AttributeError("a Drawing is immutable")

    # ------------------------------------------------------------------ facts
    @property
    def n_strokes(self) -> int:
        return len(self.strokes)

    @property
    def dim(self) -> int:
        return self.strokes[0].shape[1]

    def __len__(self) -> int:
        """Total number of samples over all strokes."""
        return sum(len(s) for s in self.strokes)

    def __repr__(self) -> str:
        sizes = ", ".join(str(len(s)) for s in self.strokes)
        pen = ", lifted" if self.lifted else ""
        return f"Drawing({counted(self.n_strokes, 'stroke')} of [{sizes}] samples, d={self.dim}{pen})"

    def __eq__(self, other) -> bool:
        return (isinstance(other, Drawing) and self.gaps == other.gaps and self.lifted == other.lifted
                and self.n_strokes == other.n_strokes
                and all(a.shape == b.shape and np.array_equal(a, b)
                        for a, b in zip(self.strokes, other.strokes)))

    __hash__ = None

    def __reduce__(self):
        return (Drawing, (list(self.strokes), self.gaps, self.lifted))

    @property
    def stroke_lengths(self) -> np.ndarray:
        """Path length of each stroke (n,)."""
        return _stroke_lengths(self.strokes)

    @property
    def arc_length(self) -> float:
        """Total inked path length (pen-up travel not counted)."""
        return float(self.stroke_lengths.sum())

    @property
    def points(self) -> np.ndarray:
        """All samples, strokes concatenated (N, d) — no pen-up samples between them."""
        return np.concatenate(self.strokes)

    # ------------------------------------------------------------------ transforms
    def moved(self, transform: Similarity) -> Drawing:
        """Every stroke mapped by ``transform``."""
        return Drawing([transform.apply(s) for s in self.strokes], self.gaps, self.lifted)

    def cut(self, fraction: float) -> Drawing:
        """The prefix drawn up to ``fraction`` (0 < f ≤ 1) of the total inked arc length: the
        strokes before, and the stroke it falls in up to the first sample at or past that
        length. A cut that takes a whole stroke ends at the lift (``lifted``); ``cut(1)`` is
        the whole drawing, lifted."""
        f = float(fraction)
        if not 0 < f <= 1:
            raise ValueError(f"fraction must be in (0, 1], got {plain_number(fraction)}")
        target = f * self.arc_length
        tol = 1e-9 * max(self.arc_length, 1e-300)
        done = 0.0
        for i, s in enumerate(self.strokes):
            seg = np.linalg.norm(np.diff(s, axis=0), axis=1)
            if done + seg.sum() >= target - tol:
                cum = done + np.concatenate([[0.0], np.cumsum(seg)])
                k = min(int(np.searchsorted(cum, target - tol)) + 1, len(s))
                lifted = k == len(s) and cum[-1] <= target + tol
                return Drawing([*self.strokes[:i], s[:k]], self.gaps[:i], lifted)
            done += float(seg.sum())
        return Drawing(self.strokes, self.gaps, True)


def _gap(g, i: int) -> float:
    if isinstance(g, (int, float, np.integer, np.floating)) and not isinstance(g, bool) and g == 0:
        return 0.0
    return positive(g, f"pen-up gap {i + 1}")


def as_drawing(value, name: str = "drawing", dim: int | None = None) -> Drawing:
    """``value`` as a :class:`Drawing`: a Drawing as it is (checked for ``dim``), a single
    ``(T, d)`` array (or anything :func:`~p2a.validation.as_trajectory` takes) as a
    one-stroke drawing. ``ValueError`` names the problem.

    >>> as_drawing([[0, 0], [1, 0]]).n_strokes
    1
    """
    if isinstance(value, Drawing):
        drawing = value
    else:
        drawing = Drawing([as_trajectory(value, name, min_len=1, dim=dim)])
    if dim is not None and drawing.dim != dim:
        raise ValueError(f"{name} must have strokes of shape (T, {dim}), got d={drawing.dim}")
    return drawing


__all__ = ["Drawing", "as_drawing"]
