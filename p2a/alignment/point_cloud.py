"""Order-free matching of two drawings as clouds of inked points (iterative closest points).

People draw a character's strokes in their own number, order and direction: a "t" may be one
stroke or two, its cross first or last. Two finished drawings of one character still cover
the same ink. :func:`cloud_points` resamples a drawing's strokes by arc length to points in
proportion to each stroke's length (pen-up travel is not ink); :func:`match_clouds` finds the
similarity that lays one cloud on the other by iterating closest-point correspondences, both
ways, each followed by the least-squares similarity (Besl & McKay's ICP, IEEE TPAMI 14(2),
1992, with Umeyama's similarity step, :func:`~p2a.alignment.procrustes.fit_points`), started
from the clouds' centroids and spreads, unturned. Its misfit is the symmetric mean distance
to the nearest point of the other cloud (a chamfer distance), over the target's inked length:
0 for the same drawing moved, whatever its strokes' order and direction.
"""

from __future__ import annotations

import numpy as np

from p2a.alignment.procrustes import fit_points
from p2a.geometry.paths import arc_length_resample, path_length
from p2a.geometry.similarity import Similarity

#: points of a drawing's cloud, shared among its strokes by their length
CLOUD_POINTS = 64
#: closest-point iterations
ICP_ITERATIONS = 10


def cloud_points(strokes, points: int = CLOUD_POINTS, least: int = 2) -> np.ndarray:
    """The inked points of ``strokes`` (a sequence of (T_i, d)), each stroke resampled by arc
    length to a share of ``points`` in proportion to its length (at least ``least``): (n, d).

    >>> bar = np.c_[np.linspace(0, 3, 4), np.zeros(4)]
    >>> cloud_points([bar, bar[:2] + [0, 1]], points=8).shape
    (8, 2)
    """
    lengths = np.array([path_length(s) for s in strokes])
    total = max(float(lengths.sum()), 1e-300)
    counts = [max(least, int(round(points * L / total))) for L in lengths]
    return np.concatenate([arc_length_resample(np.asarray(s, float), c) for s, c in zip(strokes, counts)])


def _nearest_both(a: np.ndarray, b: np.ndarray):
    """From one distance matrix: for each point of ``a`` (n, d) the nearest of ``b`` (m, d)
    and its distance, and for each of ``b`` the nearest of ``a`` and its distance."""
    d2 = np.sum((a[:, None, :] - b[None, :, :]) ** 2, axis=2)
    fwd, back = np.argmin(d2, axis=1), np.argmin(d2, axis=0)
    return (fwd, np.sqrt(d2[np.arange(len(a)), fwd]), back, np.sqrt(d2[back, np.arange(len(b))]))


def _start(source: np.ndarray, target: np.ndarray) -> Similarity:
    """Centroid onto centroid, RMS spread onto RMS spread, unturned."""
    cs, ct = source.mean(axis=0), target.mean(axis=0)
    ss = np.sqrt(np.mean(np.sum((source - cs) ** 2, axis=1)))
    st = np.sqrt(np.mean(np.sum((target - ct) ** 2, axis=1)))
    scale = st / ss if ss > 0 and st > 0 else 1.0
    return Similarity.about(cs, scale, 0.0, to=ct)


def match_clouds(source: np.ndarray, target: np.ndarray, length: float,
                 iterations: int = ICP_ITERATIONS) -> tuple[Similarity, float]:
    """The similarity laying the cloud ``source`` (n, d) on ``target`` (m, d), and its misfit:
    the symmetric mean nearest-point distance over ``length`` (the target's inked length).

    >>> a = np.c_[np.linspace(0, 1, 9), np.linspace(0, 1, 9) ** 2]
    >>> b = np.array([[0.2, 0.8], [0.3, 0.9], [0.4, 0.9]])
    >>> src = cloud_points([a, b])
    >>> tgt = 2 * cloud_points([b[::-1], a]) + 1      # strokes in the other order and direction
    >>> T, misfit = match_clouds(src, tgt, 2 * (path_length(a) + path_length(b)))
    >>> round(T.scale, 6), misfit < 1e-9
    (2.0, True)

    ICP finds the nearest local optimum from its start (unturned): a drawing turned far from
    the skill is matched only in part, so its misfit says how well the clouds were laid on
    each other, not that they could not be.
    """
    T = _start(source, target)
    best = (np.inf, T)
    for step in range(iterations + 1):
        fwd, d_fwd, back, d_back = _nearest_both(T.apply(source), target)
        misfit = 0.5 * (d_fwd.mean() + d_back.mean())
        if misfit < best[0]:
            best = (misfit, T)
        if step == iterations or misfit <= 1e-12 * max(length, 1e-300):
            break
        T, _ = fit_points(np.concatenate([source, source[back]]),
                          np.concatenate([target[fwd], target]))
    return best[1], float(best[0]) / max(length, 1e-300)


__all__ = ["cloud_points", "match_clouds", "CLOUD_POINTS", "ICP_ITERATIONS"]
