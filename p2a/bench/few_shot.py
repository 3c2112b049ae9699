"""The few-shot study: a skill learned from K renditions, prompted by the shape's other demos.

For each single-shape LASA set, demos 0 … K−1 are the renditions and each remaining demo
(``first_prompt`` on, so every K sees the same prompts) is a prompt: moved by a random
similarity (scale 0.5–2, rotation, shift ±0.2 m), cut at each fraction of its arc length and
jittered, as :func:`p2a.bench.cases.make_cases` makes the benchmark's cases. Scored: the shape
error of the continuation and whether the truth lies in the tube.

    >>> from p2a import GeoGP
    >>> rows = few_shot_rows(GeoGP, ["Sshape"], ks=[1, 2], fractions=[0.5], max_prompts=1)
    >>> [r["k"] for r in rows], all(r["shape_error"] < 0.2 for r in rows)
    ([1, 2], True)
"""

from __future__ import annotations

import time

import numpy as np

from p2a.bench.cases import make_cases
from p2a.datasets.lasa import load_shape
from p2a.metrics import shape_error
from p2a.uncertainty import coverage, scores

__all__ = ["fit_few_shot_calibration", "fit_repeat_calibration", "few_shot_predictions",
           "few_shot_rows", "repeat_predictions", "repeat_rows", "recognition_rows",
           "scale_rows", "summarise_few_shot", "summarise_recognition", "summarise_scale",
           "truth_coverage"]


def few_shot_predictions(make_model, shapes, ks=(1, 2, 3, 5), fractions=(0.3, 0.5),
                         jitter=(0.0005,), first_prompt: int | None = 5, seed: int = 0,
                         max_prompts: int | None = None):
    """Yield ``(shape, k, fit_s, case, prediction)`` for every case: K renditions (demos
    0 … K−1) fitted once per (shape, K), prompts from demo ``first_prompt`` on (None: from
    demo K on, every demo not a rendition)."""
    for name in shapes:
        demos = load_shape(name)
        every = make_cases([name], fractions, jitter, seed=seed)
        for k in ks:
            cases = [c for c in every if c.demo >= (k if first_prompt is None else first_prompt)]
            if max_prompts is not None:
                cases = cases[:max_prompts]
            t0 = time.perf_counter()
            model = make_model().fit(demos[:k] if k > 1 else demos[0])
            fit_s = time.perf_counter() - t0
            for c in cases:
                yield name, k, fit_s, c, model.predict(c.prompt)


def few_shot_rows(make_model, shapes, ks=(1, 2, 3, 5), fractions=(0.3, 0.5), jitter=(0.0005,),
                  first_prompt: int | None = 5, seed: int = 0, max_prompts: int | None = None,
                  levels=(0.5, 0.8, 0.95)) -> list[dict]:
    """One row per (shape, K, prompt) of :func:`few_shot_predictions`: ``shape_error``,
    ``steps``, ``horizon``, ``fit_s``, ``calibration`` (the tube's), the truth's coverage by
    the tube at each of ``levels`` (``covered_<level>``) and the 95 % half-width's median over
    the median distance to the truth (``width_ratio``)."""
    return [_row(pred, case, name, k, fit_s, levels) for name, k, fit_s, case, pred in
            few_shot_predictions(make_model, shapes, ks, fractions, jitter, first_prompt, seed,
                                 max_prompts)]


def fit_few_shot_calibration(make_model, shapes, ks=(2, 3, 5), fractions=(0.2, 0.3, 0.4, 0.5),
                             jitter=(0.0, 0.0005), seed: int = 0, name: str = "few_shot"):
    """A tube calibration (:func:`p2a.uncertainty.fit_calibration`) for skills of several
    renditions, fitted on the cases of ``shapes`` with K in ``ks`` (prompts: every demo not a
    rendition)."""
    from p2a.uncertainty import fit_calibration

    records = _tube_records(few_shot_predictions(make_model, shapes, ks, fractions, jitter, None,
                                                 seed))
    info = {"fitted_on": "LASA few-shot cases: K renditions (demos 0..K-1), prompts the other "
                         "demos, moved and jittered", "shapes": list(shapes), "ks": list(ks),
            "fractions": list(fractions), "jitter": list(jitter), "cases": len(records)}
    return fit_calibration(records, name, info)


def repeat_predictions(make_model, demos, ks=(2, 3, 5), fractions=(0.3, 0.5),
                       jitter_steps=(0.1,), warps=(0.005, 0.01, 0.02), seed: int = 0,
                       half: str = "dev"):
    """Yield ``(shape, k, fit_s, case, prediction)`` for the demonstrator's own repeats
    (:func:`p2a.bench.repeats.rendition_repeat_cases`): K warped repeats of each of ``demos``
    are a skill's renditions, one more is its prompt."""
    from p2a.bench.repeats import rendition_repeat_cases

    for k in ks:
        shape = None
        for renditions, case in rendition_repeat_cases(demos, k, fractions, jitter_steps, seed,
                                                       half, warps=warps):
            if case.shape != shape:   # the cases of one demo share its renditions: fit once
                t0 = time.perf_counter()
                model = make_model().fit(renditions if k > 1 else renditions[0])
                shape, fit_s = case.shape, time.perf_counter() - t0
            yield case.shape, k, fit_s, case, model.predict(case.prompt)


def repeat_rows(make_model, demos, ks=(2, 3, 5), fractions=(0.3, 0.5), jitter_steps=(0.1,),
                warps=(0.005, 0.01, 0.02), seed: int = 0, half: str = "dev",
                levels=(0.5, 0.8, 0.95)) -> list[dict]:
    """One row per case of :func:`repeat_predictions`, as :func:`few_shot_rows` scores it."""
    return [_row(pred, case, name, k, fit_s, levels) for name, k, fit_s, case, pred in
            repeat_predictions(make_model, demos, ks, fractions, jitter_steps, warps, seed, half)]


def fit_repeat_calibration(make_model, demos, k: int, fractions=(0.2, 0.3, 0.4, 0.5),
                           jitter_steps=(0.0, 0.1, 0.25), warps=(0.005, 0.01, 0.02),
                           seed: int = 0, name: str = "few_shot_repeat"):
    """A tube calibration for skills of ``k`` renditions that the demonstrator repeated,
    fitted on :func:`repeat_predictions` of ``demos``."""
    from p2a.uncertainty import fit_calibration

    records = _tube_records(repeat_predictions(make_model, demos, (k,), fractions, jitter_steps,
                                               warps, seed))
    info = {"fitted_on": "the demonstrator's repeats (LASA references, corpus): K warped, "
                         "moved repeats as renditions, one more as the prompt, cut and jittered",
            "ks": [int(k)], "fractions": list(fractions), "jitter_steps": list(jitter_steps),
            "warps": list(warps), "demos": len(demos), "cases": len(records)}
    return fit_calibration(records, name, info)


def _tube_records(predictions) -> list[dict]:
    """What :func:`p2a.uncertainty.fit_calibration` fits on, from ``(shape, k, fit_s, case,
    prediction)`` tuples: each prediction's tube inputs and positions with its case's truth
    (predictions without samples or tube inputs left out)."""
    return [{"inputs": pred.tube_inputs, "positions": pred.positions, "truth": case.truth}
            for _, _, _, case, pred in predictions if pred.steps and pred.tube_inputs is not None]


def recognition_rows(make_library, names, k: int, fractions=(0.3, 0.5, 0.7, 0.9),
                     jitter=(0.0005,), seed: int = 0) -> list[dict]:
    """Open-set recognition with K renditions: of the single-shape sets ``names``, every
    second one (``names[0::2]``) is a skill of the library made by ``make_library()`` (demos
    0 … K−1 as its renditions), the others are absent; every demo from K on of every set is a
    prompt. One row per prompt: ``known``, ``committed``, ``correct`` (committed to its own
    skill), ``wrong`` (committed to another), ``fraction``. The library should carry an
    open-set rule (``SkillLibrary``'s default, ``open_set="default"``); with ``open_set=None``
    every prompt commits."""
    known = list(names[0::2])
    lib = make_library()
    for name in known:
        demos = load_shape(name)
        lib.add(name, demos[:k] if k > 1 else demos[0])
    rows = []
    for c in make_cases(list(names), fractions, jitter, seed=seed):
        if c.demo < k:
            continue
        cl = lib.classify(c.prompt)
        rows.append({"shape": c.shape, "half": c.half, "k": k, "fraction": c.fraction,
                     "known": c.shape in known, "committed": cl.committed,
                     "correct": cl.committed and cl.skill == c.shape,
                     "wrong": cl.committed and cl.skill != c.shape, "unknown": cl.unknown})
    return rows


def summarise_recognition(rows: list[dict]) -> list[dict]:
    """Per (K, fraction): the share of known-shape prompts committed correctly and wrongly,
    and of absent-shape prompts committed (to any skill)."""
    out = []
    for k in sorted({r["k"] for r in rows}):
        for f in sorted({r["fraction"] for r in rows}):
            part = [r for r in rows if r["k"] == k and r["fraction"] == f]
            kn, ab = [r for r in part if r["known"]], [r for r in part if not r["known"]]
            out.append({"k": k, "fraction": f, "known": len(kn), "absent": len(ab),
                        "correct": float(np.mean([r["correct"] for r in kn])) if kn else float("nan"),
                        "wrong": float(np.mean([r["wrong"] for r in kn])) if kn else float("nan"),
                        "absent_committed": float(np.mean([r["committed"] for r in ab])) if ab
                        else float("nan")})
    return out


def scale_rows(make_library, shapes, ks=(1, 3), skills: int = 1000,
               fractions=(0.3, 0.5, 0.7, 0.9), jitter=(0.0005,), seed: int = 0,
               library_shapes=None, rivals=None, max_prompts: int | None = None) -> list[dict]:
    """Commits among many skills: one library made by ``make_library()`` holds every set of
    ``library_shapes`` (default: ``shapes``), each learned from K renditions (demos 0 … K−1),
    and the ``rivals`` (``(name, demo)`` pairs, one rendition each; default: distractors
    (:func:`p2a.bench.distractors.distractors`, ``seed``) filling the library up to ``skills``).
    The rivals are fitted once; only the shapes' skills are refitted per K of ``ks``. Prompts:
    each of ``shapes``' demos from K on (at most ``max_prompts`` per (shape, K)), moved, cut at
    ``fractions``, jittered (:func:`p2a.bench.cases.make_cases`).

    One row per (prompt, rule): ``open_set`` the library's rule's name, and, where the library
    has one, also ``"none"``: the same classification without the rule (its ``best`` skill,
    committed unless ambiguous; the rule only gates, so this is what ``open_set=None``
    returns). ``correct`` (committed to the prompt's skill), ``wrong`` (to another),
    ``no_commit`` (``unknown`` or ``ambiguous``), ``skill`` (the committed one, or ""),
    ``best``, ``skills`` (the library's size), and what a commit rule could be fitted on
    (:func:`_top_two`): ``aligned``, ``score_best``, ``score_second``, ``second``, ``matched``,
    ``score_own``, and ``indexed`` (the prompt's own skill was aligned: in a library of more
    than ``index["above"]`` skills, among the signature index's candidates).

    >>> from p2a import SkillLibrary
    >>> rows = scale_rows(lambda: SkillLibrary(model={"train": False}), ["Sshape"], ks=[1],
    ...                   skills=3, fractions=[0.9], max_prompts=1)
    >>> [(r["open_set"], r["skills"], r["correct"]) for r in rows]
    [('default', 3, True), ('none', 3, True)]
    """
    from p2a.bench.distractors import distractors

    shapes = list(shapes)
    library_shapes = list(shapes if library_shapes is None else library_shapes)
    if set(shapes) - set(library_shapes):
        raise ValueError(f"prompted shapes {sorted(set(shapes) - set(library_shapes))} are not "
                         "in the library")
    if rivals is None:
        if int(skills) < len(library_shapes):
            raise ValueError(f"a library of {skills} skills cannot hold {len(library_shapes)} shapes")
        rivals = distractors(int(skills) - len(library_shapes), seed=seed)
    lib = make_library()
    every = make_cases(shapes, fractions, jitter, seed=seed)
    rows = []
    for i, k in enumerate(ks):
        for name in library_shapes:
            demos = load_shape(name)
            lib.add(name, demos[:k] if k > 1 else demos[0], replace=i > 0)
        if i == 0:
            for name, demo in rivals:
                lib.add(name, demo)
        for name in shapes:
            cases = [c for c in every if c.shape == name and c.demo >= k][:max_prompts]
            rows += [r for c in cases for r in _scale_rows(lib, lib.classify(c.prompt), c, k)]
    return rows


def _scale_rows(lib, cl, case, k: int) -> list[dict]:
    """:func:`scale_rows`'s rows of one prompt's classification ``cl``: with the library's
    rule, and (if it has one) without."""
    base = {"shape": case.shape, "half": case.half, "k": k, "case": case.case_id,
            "fraction": case.fraction, "skills": len(lib), "best": cl.best, **_top_two(cl, case)}
    ruled = [(lib.open_set.name if lib.open_set is not None else "none", cl.committed,
              cl.skill, cl.unknown)]
    if lib.open_set is not None:
        ruled.append(("none", cl.best is not None and not cl.ambiguous, cl.best, False))
    rows = []
    for rule, committed, skill, unknown in ruled:
        rows.append({**base, "open_set": rule, "skill": skill if committed else "",
                     "committed": committed, "correct": committed and skill == case.shape,
                     "wrong": committed and skill != case.shape, "no_commit": not committed,
                     "unknown": unknown, "ambiguous": bool(cl.ambiguous) and not unknown})
    return rows


def _top_two(cl, case) -> dict:
    """The measurements a commit rule is fitted on: ``aligned`` (skills scored), ``score_best``
    and ``score_second`` (the best two scores), ``second`` (the runner-up's name), ``matched``
    (the best skill's matched fraction, :attr:`~p2a.skills.library.Classification.
    matched_fraction`, as the open-set rule reads it) and ``score_own`` (the prompt's own
    skill's score; NaN where the index left it out) and ``indexed`` (it was not left out)."""
    order = sorted(cl.scores, key=cl.scores.get)
    return {"aligned": len(order), "score_best": cl.scores[order[0]],
            "score_second": cl.scores[order[1]] if len(order) > 1 else float("nan"),
            "second": order[1] if len(order) > 1 else "",
            "matched": cl.matched_fraction,
            "score_own": cl.scores.get(case.shape, float("nan")), "indexed": case.shape in cl.scores}


def summarise_scale(rows: list[dict]) -> list[dict]:
    """Per (rule, K, fraction) of :func:`scale_rows`: ``prompts``, ``skills``, the counts
    ``correct`` / ``wrong`` / ``no_commit`` (of which ``unknown`` and ``ambiguous``) and
    ``indexed`` (the prompt's own skill among those aligned: the index's recall) and their
    shares of the prompts (``correct_share``, ...)."""
    out = []
    for rule in dict.fromkeys(r["open_set"] for r in rows):
        for k in sorted({r["k"] for r in rows}):
            for f in sorted({r["fraction"] for r in rows}):
                part = [r for r in rows if r["open_set"] == rule and r["k"] == k and r["fraction"] == f]
                if not part:
                    continue
                s = {"open_set": rule, "k": k, "fraction": f, "prompts": len(part),
                     "skills": max(r["skills"] for r in part)}
                for key in ("correct", "wrong", "no_commit", "unknown", "ambiguous", "indexed"):
                    s[key] = int(sum(bool(r.get(key, True)) for r in part))
                    s[f"{key}_share"] = s[key] / len(part)
                out.append(s)
    return out


def truth_coverage(pred, truth: np.ndarray, level: float) -> float:
    """The tube's coverage of one case at ``level``, read both ways as it is calibrated (the
    mean of the predicted samples' and the true samples' shares inside the tube)."""
    sigma = pred.calibration.sigma(pred.tube_inputs)
    a, b = scores(pred.positions, sigma, truth)
    return float(np.mean(coverage(a, b, pred.calibration.quantile(level))))


def _row(pred, case, name: str, k: int, fit_s: float, levels) -> dict:
    row = {"shape": name, "half": case.half, "k": k, "case": case.case_id, "fraction": case.fraction,
           "steps": pred.steps, "horizon": len(case.truth), "fit_s": fit_s,
           "stop_reason": pred.stop_reason, "calibration": getattr(pred.calibration, "name", None)}
    row["shape_error"] = float(shape_error(case.truth, pred.positions)) if pred.steps else float("nan")
    if pred.steps and pred.tube_inputs is not None:
        for level in levels:
            row[f"covered_{level:g}"] = float(truth_coverage(pred, case.truth, level))
        d = np.min(np.linalg.norm(pred.positions[:, None] - case.truth[None], axis=2), axis=1)
        row["width_ratio"] = float(np.median(pred.tube(0.95)) / max(np.median(d), 1e-12))
    return row


def summarise_few_shot(rows: list[dict]) -> list[dict]:
    """Per (half, K): cases, median and p90 shape error, mean coverage per level, median width
    ratio, median fit time."""
    out = []
    for half in sorted({r["half"] for r in rows}):
        for k in sorted({r["k"] for r in rows}):
            part = [r for r in rows if r["half"] == half and r["k"] == k]
            if not part:
                continue
            e = np.array([r["shape_error"] for r in part], float)
            e = np.where(np.isfinite(e), e, 1.0)
            s = {"half": half, "k": k, "cases": len(part), "median": float(np.median(e)),
                 "p90": float(np.quantile(e, 0.9)),
                 "fit_s": float(np.median([r["fit_s"] for r in part]))}
            for key in sorted({key for r in part for key in r if key.startswith("covered_")}):
                s[key] = float(np.mean([r[key] for r in part if key in r]))
            ratios = [r["width_ratio"] for r in part if "width_ratio" in r]
            if ratios:
                s["width_ratio"] = float(np.median(ratios))
            out.append(s)
    return out
