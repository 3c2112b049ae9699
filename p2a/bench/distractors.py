"""Distractor skills: many demonstrations of shapes that are none of the benchmark's.

A large library is mostly skills a given prompt is not. These are LASA-sized (longest side
0.08–0.2 m) 200-sample strokes, resampled by arc length, of two families: random smooth
splines through 4–8 random control points, and closed outlines (circles, ellipses,
polygons with rounded corners) warped by a random radial profile and opened at a random
point. They come from their own seeds — never the corpus's (:mod:`p2a.datasets.corpus`) — and no
setting is tuned on them.

:func:`rendition_ceiling` measures how far any choice of a shape's demonstration could take a
classifier that ranks skills by alignment score against such distractors.

    >>> demos = distractors(3)
    >>> len(demos), demos[0][1].shape
    (3, (200, 2))
"""

from __future__ import annotations

import zlib

import numpy as np
from scipy.interpolate import CubicSpline

from p2a.geometry.paths import arc_length_resample
from p2a.geometry.similarity import rotation

SEED_SALT = zlib.crc32(b"p2a distractors")


def _spline(rng: np.random.Generator) -> np.ndarray:
    n = int(rng.integers(4, 9))
    pts = np.cumsum(rng.normal(size=(n, 2)), axis=0)
    t = np.linspace(0, 1, n)
    cs = CubicSpline(t, pts, axis=0)
    return cs(np.linspace(0, 1, 2000))


def _outline(rng: np.random.Generator) -> np.ndarray:
    th = np.linspace(0, 2 * np.pi, 2000)
    kind = int(rng.integers(3))
    if kind == 0:      # ellipse
        r = np.ones_like(th)
    elif kind == 1:    # rounded polygon
        sides = int(rng.integers(3, 8))
        r = 1.0 + 0.15 * np.cos(sides * th)
    else:              # blob
        r = 1.0 + sum(rng.normal(scale=0.15 / k) * np.cos(k * th + rng.uniform(0, 2 * np.pi))
                      for k in range(2, 6))
    pts = np.c_[r * np.cos(th), float(rng.uniform(0.4, 1.0)) * r * np.sin(th)]
    start = int(rng.integers(len(th)))
    open_to = float(rng.uniform(0.6, 0.95))   # how much of the outline the stroke draws
    pts = np.roll(pts[:-1], -start, axis=0)
    pts = pts[: int(open_to * len(pts))]
    return pts[::-1] if rng.random() < 0.5 else pts


def distractors(n: int, seed: int = 0, samples: int = 200) -> list[tuple[str, np.ndarray]]:
    """``n`` named distractor demonstrations ``(name, (samples, 2) metres)``."""
    out = []
    for i in range(int(n)):
        rng = np.random.default_rng([SEED_SALT, seed, i])
        family = "spline" if i % 2 == 0 else "outline"
        pts = _spline(rng) if family == "spline" else _outline(rng)
        pts = pts - pts.mean(axis=0)
        pts = pts @ rotation(rng.uniform(-np.pi, np.pi)).T
        pts *= rng.uniform(0.08, 0.2) / np.ptp(pts, axis=0).max()
        out.append((f"distractor_{family}_{i:04d}", arc_length_resample(pts, samples)))
    return out


def rendition_ceiling(cases, rivals, alignment) -> dict:
    """How far a library that ranks by ``alignment``'s score could go against ``rivals``.

    ``cases`` are :class:`p2a.bench.cases.Case` prompts of LASA shapes (another demonstration
    of the shape, moved); ``rivals`` are demonstrations (each (T, 2)) that are none of the shapes. For each
    prompt, every *other* rendition of its shape (each demonstration but the prompt's own, the
    library's reference demo among them) and every rival is aligned with it. Returns
    ``prompts``; ``ceiling``, the share of prompts where some rendition scores better than
    every rival: the top-1 of a library that held, for every prompt, the one rendition that
    suits it best (an oracle), so no choice of demonstration does better; ``reference``, the
    share where the library's reference demo beats every rival; and per prompt
    ``best_rendition`` / ``best_rival`` scores.

    >>> from p2a import GeoGP
    >>> from p2a.bench.cases import make_cases
    >>> cases = make_cases(["CShape"], fractions=[0.5], jitter=[0.0], max_targets=1)
    >>> line = np.c_[np.linspace(0, 0.1, 200), np.zeros(200)]
    >>> rendition_ceiling(cases, [line], GeoGP().alignment)["ceiling"]
    1.0
    """
    from p2a.datasets import lasa

    rivals = [np.asarray(r, float) for r in rivals]
    if not cases or not rivals:
        raise ValueError("rendition_ceiling needs at least one case and one rival")
    renditions: dict[str, list[np.ndarray]] = {}
    best_rendition, best_rival, reference = [], [], []
    for case in cases:
        if case.shape not in renditions:
            renditions[case.shape] = lasa.load_shape(case.shape, n_samples=len(case.target))
        others = [(i, d) for i, d in enumerate(renditions[case.shape]) if i != case.demo]
        scores = [a.score for a in alignment.align_many([d for _, d in others], case.prompt)]
        rival = min(a.score for a in alignment.align_many(rivals, case.prompt))
        best_rendition.append(min(scores))
        best_rival.append(rival)
        reference.append(scores[[i for i, _ in others].index(case.reference)] < rival)
    beats = np.array(best_rendition) < np.array(best_rival)
    return {"prompts": len(cases), "rivals": len(rivals), "ceiling": float(beats.mean()),
            "reference": float(np.mean(reference)), "best_rendition": best_rendition,
            "best_rival": best_rival}


__all__ = ["distractors", "rendition_ceiling"]
