"""Prompts drawn at another pace: another demonstration of the shape, moved, and redrawn faster or slower.

A prompt streamed from a hand (20 Hz in the takeover) carries its pace in its sample count: a
skill drawn twice as fast as its demonstration reaches the same point in half the samples.
For each LASA case (:func:`p2a.bench.cases.make_cases`: another demonstration under a random
similarity) the target is redrawn ``rate`` times as fast at the same sampling rate
(:func:`redrawn`), jittered, and cut at ``fraction`` of its arc length. Scored: the shape
error of the continuation (÷ its path length) and, given a skill library, whether the library
names the prompt's skill.

    >>> from p2a import ProcrustesReplay
    >>> rows = tempo_rows(ProcrustesReplay, ["Angle"], rates=[0.5, 2.0], max_targets=1)
    >>> [(r["rate"], r["prompt_length"]) for r in rows]
    [(0.5, 187), (2.0, 48)]
"""

from __future__ import annotations

import zlib

import numpy as np

from p2a.bench.cases import cut_index, make_cases, with_models
from p2a.metrics import shape_error


def redrawn(points: np.ndarray, rate: float) -> np.ndarray:
    """``points`` (T, d), sampled uniformly in time, drawn ``rate`` times as fast and sampled
    at the same rate: linear interpolation in time onto round((T − 1) / rate) + 1 samples."""
    points = np.asarray(points, dtype=float)
    rate = float(rate)
    if not np.isfinite(rate) or rate <= 0:
        raise ValueError(f"rate must be > 0, got {rate!r}")
    if points.ndim != 2 or len(points) < 2:
        raise ValueError(f"points must have shape (T>=2, d), got {points.shape}")
    n = max(int(round((len(points) - 1) / rate)) + 1, 2)
    t_old, t_new = np.linspace(0.0, 1.0, len(points)), np.linspace(0.0, 1.0, n)
    return np.column_stack([np.interp(t_new, t_old, points[:, j]) for j in range(points.shape[1])])


def tempo_rows(make_model, shapes, rates=(0.5, 1.0, 2.0), fraction: float = 0.5,
               jitter: float = 0.0005, seed: int = 0, min_prompt: int = 12,
               max_targets: int | None = None, library=None) -> list[dict]:
    """One row per (case, rate): ``shape_error``, ``prompt_length`` and ``matched_length``
    (samples; -1 when the model does not report it), ``steps``, ``stop_reason``; with a
    :class:`p2a.SkillLibrary` ``library`` (it should hold every shape), also
    ``classified_as`` (its best skill) and ``top1`` (that skill is the case's shape). The
    jitter (std, in the prompt's units) is drawn once per case and rate, from ``seed``."""
    cases = make_cases(shapes, fractions=[fraction], jitter=[0.0], seed=seed,
                       max_targets=max_targets)
    rows = []
    for case, model in with_models(cases, make_model):
        for rate in rates:
            target = redrawn(case.target, rate)
            k = cut_index(target, float(fraction), min_prompt)
            rng = np.random.default_rng([seed, zlib.crc32(f"{case.case_id}/{rate:g}".encode())])
            prompt = target[:k] + float(jitter) * rng.standard_normal((k, target.shape[1]))
            pred = model.predict(prompt)
            row = {"case": case.case_id, "shape": case.shape, "rate": float(rate),
                   "shape_error": float(shape_error(target[k:], pred.positions))
                   if pred.steps else 1.0,
                   "prompt_length": k,
                   "matched_length": int(pred.info.get("matched_length", -1)),
                   "steps": pred.steps, "stop_reason": pred.stop_reason}
            if library is not None:
                best = library.classify(prompt).best
                row.update(classified_as=best, top1=best == case.shape)
            rows.append(row)
    return rows


__all__ = ["redrawn", "tempo_rows"]
