"""Repeat cases: the demonstration itself, moved, as its own prompt (the takeover's situation).

In the takeover the operator teleoperates a moved, turned and scaled copy of the demonstrated
shape, so the prompt repeats the demonstration up to sensor noise. The cross-demo cases of
:mod:`p2a.bench.cases` never do. These cases calibrate the tube's low-misfit regime
(:mod:`p2a.uncertainty`): each demonstration is moved by a random similarity (rotation,
log-uniform scale 0.5–2, shift ±0.2 m), optionally warped — no one repeats a motion exactly:
a smooth random displacement along the curve, three sine harmonics per axis of arc length
with random phases, whose largest offset is ``warps`` × the demo's bounding-box diagonal —
cut at each fraction of its arc length, and jittered by i.i.d. Gaussian noise of
``jitter_steps`` × its mean sample spacing. The truth is the warped continuation: what this
repeat went on to draw.

    >>> from p2a.datasets.corpus import corpus
    >>> cases = repeat_cases([(s.name, s.points) for s in corpus(kinds="short")[:1]], [0.5], [0.0])
    >>> c = cases[0]
    >>> bool(np.allclose(np.vstack([c.prompt, c.truth]), c.target))
    True
"""

from __future__ import annotations

import zlib

import numpy as np

from p2a.bench.cases import Case, cut_index
from p2a.geometry.paths import arc_length, path_length
from p2a.geometry.similarity import Similarity


def _warp(points: np.ndarray, amplitude: float, rng: np.random.Generator) -> np.ndarray:
    """``points`` displaced smoothly along their arc length; the largest offset is
    ``amplitude`` (points' units)."""
    if amplitude <= 0:
        return points
    s = arc_length(points)
    u = s / max(s[-1], 1e-300)
    field = np.zeros_like(points)
    for k in (1, 2, 3):
        phase = rng.uniform(0, 2 * np.pi, 2)
        field += rng.normal(size=2) / k * np.sin(2 * np.pi * k * u[:, None] + phase)
    return points + amplitude * field / max(np.abs(field).max(), 1e-300)


def repeat_demos(half: str, skip_kinds=("long",)) -> list[tuple[str, np.ndarray]]:
    """The demos whose repeats a half holds: each LASA shape's reference demo (demo 0) and
    each corpus shape not of ``skip_kinds``, as ``(name, points)``."""
    from p2a.datasets import lasa
    from p2a.datasets.corpus import corpus

    demos = [(f"lasa/{n}", lasa.load_shape(n)[0]) for n in lasa.split_halves()[half]]
    return demos + [(f"corpus/{s.name}", s.points) for s in corpus(half=half)
                    if s.kind not in skip_kinds]


def _random_similarity(rng: np.random.Generator) -> Similarity:
    """Log-uniform scale 0.5–2, any rotation, shift ±0.2 m."""
    return Similarity(float(np.exp(rng.uniform(np.log(0.5), np.log(2.0)))),
                      float(rng.uniform(-np.pi, np.pi)), rng.uniform(-0.2, 0.2, 2))


def repeat_cases(demos, fractions, jitter_steps, seed: int = 0, half: str = "dev",
                 min_prompt: int = 12, warps=(0.0,)) -> list[Case]:
    """One :class:`~p2a.bench.cases.Case` per (demo, warp, fraction, jitter) for ``demos``, a
    list of ``(name, points (T, 2))``; the reference demo is the demo itself."""
    cases = []
    for name, demo in demos:
        demo = np.asarray(demo, float)
        rng = np.random.default_rng([seed, zlib.crc32(f"repeat/{name}".encode())])
        T = _random_similarity(rng)
        diag = float(np.linalg.norm(np.ptp(demo, axis=0)))
        for w in warps:
            target = T.apply(_warp(demo, float(w) * diag, rng))
            cases += _cut_cases(name, f"w{float(w):g}", demo, T, target, rng, fractions,
                                jitter_steps, half, min_prompt)
    return cases


def _cut_cases(name: str, tag: str, demo, T: Similarity, target, rng, fractions, jitter_steps,
               half: str, min_prompt: int) -> list[Case]:
    """The cases of one repeat ``target`` (the demo under ``T``, maybe warped): cut at each
    fraction, jittered by each of ``jitter_steps`` × its mean sample spacing (one noise draw
    from ``rng``, scaled); ids ``<name>/repeat/<tag>/f<f>/j<j>``."""
    step = path_length(target) / max(len(target) - 1, 1)
    unit_noise = rng.standard_normal(target.shape)
    cases = []
    for f in fractions:
        k = cut_index(target, float(f), min_prompt)
        for j in jitter_steps:
            cases.append(Case(
                case_id=f"{name}/repeat/{tag}/f{float(f):g}/j{float(j):g}",
                shape=name, half=half, reference=0, demo=0, fraction=float(f),
                jitter=float(j) * step, scale=T.scale, angle=T.angle,
                translation=(float(T.translation[0]), float(T.translation[1])),
                prompt=target[:k] + float(j) * step * unit_noise[:k],
                truth=target[k:].copy(), target=target, reference_demo=demo))
    return cases


def rendition_repeat_cases(demos, k: int, fractions, jitter_steps, seed: int = 0,
                           half: str = "dev", min_prompt: int = 12,
                           warps=(0.005, 0.01, 0.02)) -> list[tuple[list[np.ndarray], Case]]:
    """The demonstrator's own repeats as a skill of ``k`` renditions and its prompt: for each
    of ``demos`` (a list of ``(name, points (T, 2))``), k + 1 repeats, each moved by its own
    random similarity and warped by its own amplitude (drawn from ``warps``, × the demo's
    bounding-box diagonal); repeats 1 … k are the renditions, repeat k + 1 is the prompt, cut
    at each fraction and jittered as in :func:`repeat_cases`. Returns ``(renditions, case)``
    pairs, one per (demo, fraction, jitter).

    >>> from p2a.datasets.corpus import corpus
    >>> s = corpus(kinds="short")[0]
    >>> pairs = rendition_repeat_cases([(s.name, s.points)], 3, [0.5], [0.1])
    >>> len(pairs), len(pairs[0][0]), pairs[0][1].case_id.endswith("/k3/f0.5/j0.1")
    (1, 3, True)
    """
    out = []
    for name, demo in demos:
        demo = np.asarray(demo, float)
        rng = np.random.default_rng([seed, k, zlib.crc32(f"repeat/{name}".encode())])
        diag = float(np.linalg.norm(np.ptp(demo, axis=0)))
        repeats = []
        for _ in range(k + 1):
            T, w = _random_similarity(rng), float(rng.choice(np.asarray(warps, float)))
            repeats.append((T, T.apply(_warp(demo, w * diag, rng))))
        renditions = [r for _, r in repeats[:k]]
        T, target = repeats[k]
        out += [(renditions, c) for c in _cut_cases(name, f"k{k}", demo, T, target, rng, fractions,
                                                    jitter_steps, half, min_prompt)]
    return out


__all__ = ["rendition_repeat_cases", "repeat_cases", "repeat_demos"]
