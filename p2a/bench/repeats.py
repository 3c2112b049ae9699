"""Repeat cases: the demonstration itself, moved, as its own prompt (the takeover's situation).

In the takeover the operator teleoperates a moved, turned and scaled copy of the demonstrated
shape, so the prompt repeats the demonstration up to sensor noise. The cross-person cases of
:mod:`p2a.bench.cases` never do. These cases calibrate the tube's low-misfit regime
(:mod:`p2a.uncertainty`): each demonstration is moved by a random similarity (rotation,
log-uniform scale 0.5–2, shift ±0.2 m), cut at each fraction of its arc length, and jittered
by i.i.d. Gaussian noise of ``jitter_steps`` × its mean sample spacing.

    >>> from p2a.corpus import corpus
    >>> cases = repeat_cases([(s.name, s.points) for s in corpus(kinds="short")[:1]], [0.5], [0.0])
    >>> c = cases[0]
    >>> bool(np.allclose(np.vstack([c.prompt, c.truth]), c.target))
    True
"""

from __future__ import annotations

import zlib

import numpy as np

from p2a.bench.cases import Case, cut_index
from p2a.geometry import Similarity, path_length


def repeat_cases(demos, fractions, jitter_steps, seed: int = 0, half: str = "dev",
                 min_prompt: int = 12) -> list[Case]:
    """One :class:`~p2a.bench.cases.Case` per (demo, fraction, jitter) for ``demos``, a list
    of ``(name, points (T, 2))``; the reference demo is the demo itself."""
    cases = []
    for name, demo in demos:
        demo = np.asarray(demo, float)
        rng = np.random.default_rng([seed, zlib.crc32(f"repeat/{name}".encode())])
        T = Similarity(float(np.exp(rng.uniform(np.log(0.5), np.log(2.0)))),
                       float(rng.uniform(-np.pi, np.pi)), rng.uniform(-0.2, 0.2, 2))
        target = T.apply(demo)
        step = path_length(target) / max(len(target) - 1, 1)
        unit_noise = rng.standard_normal(target.shape)
        for f in fractions:
            k = cut_index(target, float(f), min_prompt)
            for j in jitter_steps:
                cases.append(Case(
                    case_id=f"{name}/repeat/f{float(f):g}/j{float(j):g}", shape=name, half=half,
                    reference=0, demo=0, fraction=float(f), jitter=float(j) * step,
                    scale=T.scale, angle=T.angle, translation=(float(T.translation[0]),
                                                               float(T.translation[1])),
                    prompt=target[:k] + float(j) * step * unit_noise[:k],
                    truth=target[k:].copy(), target=target, reference_demo=demo))
    return cases


__all__ = ["repeat_cases"]
