"""The ink of a drawing of several strokes, judged stroke by stroke against the true drawing:
how far the ink lies from the nearest stroke, how much of each stroke is inked, how much of
the continuation after the takeover, and the stray ink laid while the pen should be up.

Example:
    >>> import numpy as np
    >>> from p2a.drawing import Drawing
    >>> bar = np.c_[np.linspace(0.0, 0.1, 11), np.zeros(11)]
    >>> drawing = Drawing([bar, bar + [0.0, 0.05]])
    >>> ink = np.c_[np.linspace(0.0, 0.05, 101), np.full(101, 0.001)]   # half of stroke 1
    >>> m = stroke_metrics(ink, drawing, (0, 0), tolerance=0.002)
    >>> [round(c, 2) for c in m["stroke_coverage"]], round(m["ink_error_mm"], 2)
    ([0.52, 0.0], 1.0)
    >>> round(m["ink_coverage"], 2)                   # of the whole drawing (no takeover)
    0.26
"""

from __future__ import annotations

import numpy as np

from p2a.sim.physics.whiteboard import distance_to_polyline
from p2a.sim.takeover.outcome import ink_coverage

__all__ = ["stray_ink_mm", "stroke_metrics", "takeover_stroke", "stroke_distances"]


def stray_ink_mm(ink, phase: str) -> float:
    """Length (mm) of the ink laid in ``phase`` (the robot's pen-up travel): the path length
    of each of its strokes (a single point, where the pen leaves or meets the board, has
    none).

    >>> from p2a.sim.physics.whiteboard import Ink, Whiteboard
    >>> board = Whiteboard()
    >>> ink = Ink(board)
    >>> for u in (0.0, 0.001, 0.002):
    ...     ink.record(board.to_world([[u, 0.0]])[0], "lift")
    >>> stray_ink_mm(ink, "lift")
    2.0
    """
    total = 0.0
    for s in ink.strokes(phase):
        total += float(np.linalg.norm(np.diff(s, axis=0), axis=1).sum())
    return total * 1e3


def stroke_distances(points, drawing) -> np.ndarray:
    """(N, n) distance of each point (N, 2) to each stroke of ``drawing`` (a stroke of one
    sample is a point)."""
    P = np.asarray(points, float).reshape(-1, 2)
    return np.column_stack([distance_to_polyline(P, s[:, :2]) for s in drawing.strokes]) \
        if len(P) else np.zeros((0, drawing.n_strokes))


def takeover_stroke(drawing, prompt_strokes: int, takeover_at) -> tuple[int, int]:
    """Where the continuation starts on ``drawing``: (stroke, sample) nearest ``takeover_at``
    (2,) within the stroke the prompt (of ``prompt_strokes`` strokes) ended in; a prompt
    that ended at that stroke's last sample continues at the next stroke's first. (0, 0)
    when nobody took over (``takeover_at`` None): the whole drawing is the continuation.

    >>> from p2a.drawing import Drawing
    >>> bar = np.c_[np.linspace(0.0, 0.1, 11), np.zeros(11)]
    >>> d = Drawing([bar, bar + [0.0, 0.05]])
    >>> takeover_stroke(d, 1, [0.05, 0.0]), takeover_stroke(d, 1, [0.1, 0.0])
    ((0, 5), (1, 0))
    """
    if takeover_at is None or prompt_strokes < 1:
        return 0, 0
    k = min(int(prompt_strokes), drawing.n_strokes) - 1
    s = drawing.strokes[k][:, :2]
    j = int(np.argmin(np.linalg.norm(s - np.asarray(takeover_at, float)[:2], axis=1)))
    if j == len(s) - 1 and k + 1 < drawing.n_strokes:
        return k + 1, 0
    return k, j


def _resampled_count(path, spacing: float) -> int:
    length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0
    return max(int(np.ceil(length / spacing)) + 1, 2) if length > 0 else 1


def stroke_metrics(ink, drawing, start: tuple[int, int], tolerance: float,
                   spacing: float = 5e-4) -> dict:
    """The ink (N, 2) against ``drawing``'s strokes, from the continuation's ``start``
    (stroke, sample): ``ink_error_mm`` (mean distance to the nearest stroke),
    ``ink_coverage`` (share of the continuation inked within ``tolerance`` m, its strokes'
    parts weighted by length), ``stroke_coverage`` and ``stroke_ink_error_mm`` (each stroke
    whole; None where no ink lies nearest it) and ``continuation_stroke_coverage`` (the
    continuation's part of each stroke: from the takeover on; None for strokes before it,
    which the operator drew)."""
    ink = np.asarray(ink, float).reshape(-1, 2)
    D = stroke_distances(ink, drawing)
    nearest = D.argmin(axis=1) if len(ink) else np.zeros(0, int)
    cover = [ink_coverage(ink, s[:, :2], tolerance, spacing) for s in drawing.strokes]
    errors = [float(D[nearest == i, i].mean() * 1e3) if np.any(nearest == i) else None
              for i in range(drawing.n_strokes)]
    k, j = start
    parts = [drawing.strokes[k][j:, :2], *(s[:, :2] for s in drawing.strokes[k + 1:])]
    weights = np.array([_resampled_count(p, spacing) for p in parts], float)
    covered = np.array([ink_coverage(ink, p, tolerance, spacing) for p in parts])
    return dict(
        ink_error_mm=float(D.min(axis=1).mean() * 1e3) if len(ink) else float("nan"),
        ink_coverage=float((covered * weights).sum() / weights.sum()),
        stroke_coverage=cover, stroke_ink_error_mm=errors,
        continuation_stroke_coverage=[None] * k + [float(c) for c in covered])
