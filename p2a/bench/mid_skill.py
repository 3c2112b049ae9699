"""Mid-skill prompts: another demonstration of the shape, moved, prompted from part-way through the skill.

For each LASA case (:func:`p2a.bench.cases.make_cases`: another demonstration under a random
similarity) the prompt covers ``length`` of the target's arc length, starting at each of
``starts`` (fractions of its arc length; 0 is the usual prefix prompt). Scored: the shape
error of the continuation (÷ its path length) and, given a skill library, whether the library
names the prompt's skill.

    >>> from p2a import ProcrustesReplay
    >>> rows = mid_skill_rows(lambda: ProcrustesReplay(segments=True), ["Angle"], starts=[0.0, 0.3],
    ...                       max_targets=1)
    >>> sorted({r["start"] for r in rows})
    [0.0, 0.3]
"""

from __future__ import annotations

import numpy as np

from p2a.bench.cases import make_cases, with_models
from p2a.geometry.paths import arc_length
from p2a.metrics import shape_error


def mid_skill_rows(make_model, shapes, starts=(0.0, 0.1, 0.25, 0.4), length: float = 0.35,
                   seed: int = 0, min_prompt: int = 12, max_targets: int | None = None,
                   library=None) -> list[dict]:
    """One row per (case, start): ``shape_error``, ``matched_start`` (demo samples; -1 when
    the model does not report it), ``steps``, ``horizon``, ``stop_reason``; with a
    :class:`p2a.SkillLibrary` ``library`` (it should hold every shape), also
    ``classified_as`` (its best skill) and ``top1`` (that skill is the case's shape)."""
    cases = make_cases(shapes, fractions=[length], jitter=[0.0], seed=seed,
                       max_targets=max_targets)
    rows = []
    for case, model in with_models(cases, make_model):
        target = case.target
        s = arc_length(target)
        for start in starts:
            a = int(np.searchsorted(s, float(start) * s[-1]))
            b = max(int(np.searchsorted(s, s[a] + length * s[-1])), a + min_prompt)
            pred = model.predict(target[a:b])
            row = {"case": case.case_id, "shape": case.shape, "start": float(start),
                   "shape_error": float(shape_error(target[b:], pred.positions))
                   if pred.steps else 1.0,
                   "matched_start": int(pred.info.get("matched_start", -1)),
                   "steps": pred.steps, "horizon": len(target) - b,
                   "stop_reason": pred.stop_reason}
            if library is not None:
                best = library.classify(target[a:b]).best
                row.update(classified_as=best, top1=best == case.shape)
            rows.append(row)
    return rows


__all__ = ["mid_skill_rows"]
