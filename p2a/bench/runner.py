"""Run a :class:`~p2a.bench.method.Method` over benchmark cases; one flat row per case.

Completion rows (:func:`run_completion`) hold the case description (:meth:`Case.meta`) and

==================  ==========================================================================
``E``               the paper's error: sum of ``||p - p_hat||`` over the common length (m)
``n_common``        how many samples that sum covers (``min(len(truth), len(prediction))``)
``shape_error``     mean distance between the arc-length-resampled true and predicted
                    continuations, over the true continuation's path length (scale-free)
``endpoint_error``  distance between the true and predicted end points (m)
``endpoint_rel``    ``endpoint_error`` over the true continuation's path length
``steps``           predicted samples (0: the model says the motion is complete; it is then
                    scored as staying at the prompt's last sample); ``stop_reason``
``time_s``          wall time of one ``predict`` call; ``fit_s`` of the reference's ``fit``
``found_*``         the alignment found vs the case's similarity (:func:`alignment_columns`)
``error``           empty, or the exception that case raised (its metrics are then NaN)
==================  ==========================================================================

Any :class:`~p2a.predictors.base.Predictor` can be a method's model. :func:`tube_records`
collects what its tube calibration is fitted on.

Classification rows (:func:`run_classification`) hold the case description and the
library's top-1 skill, whether it is right, the true skill's rank and probability, and the
``ambiguous`` flag.
"""

from __future__ import annotations

import time
from collections.abc import Iterable

import numpy as np

from p2a.bench.cases import Case, rotation_angle
from p2a.bench.method import Method
from p2a.geometry.similarity import Similarity

METRICS = ("E", "shape_error", "endpoint_error", "endpoint_rel", "time_s")


def _progress(items, enabled: bool, desc: str):
    if not enabled:
        return items
    from tqdm.auto import tqdm

    return tqdm(items, desc=desc, unit="case", dynamic_ncols=True, mininterval=1.0)


def score(truth: np.ndarray, positions: np.ndarray, n_shape: int = 100,
          last=None) -> dict:
    """The benchmark metrics of one prediction (see the module docstring).

    An empty prediction (the model says the motion is already complete) is scored as staying
    at ``last`` (the prompt's last sample); without ``last`` it is an error.
    """
    from p2a import metrics

    d = np.asarray(truth).shape[1]
    positions = np.asarray(positions, dtype=float).reshape(-1, d)
    steps = len(positions)
    if steps == 0:
        if last is None:
            raise ValueError("the model predicted no samples")
        positions = np.asarray(last, dtype=float).reshape(1, d)
    length = metrics.path_length(truth)
    end = metrics.endpoint_error(truth, positions)
    return {
        "E": metrics.path_error(truth, positions),
        "n_common": int(min(len(truth), len(positions))),
        "shape_error": metrics.shape_error(truth, positions, n=n_shape),
        "endpoint_error": end,
        "endpoint_rel": end / length if length > 0 else float("nan"),
        "steps": int(steps),
    }


def alignment_columns(pred, case: Case) -> dict:
    """What the model's alignment found, against the similarity that made the case.

    ``found_scale_ratio`` = found scale / true scale (1 is right; the target is another
    demonstration, so only roughly), ``found_angle_error`` = wrapped found − true angle (rad;
    in 3-D the angle of the rotation between the found and the true one, ≥ 0),
    ``matched_length`` = demo samples the prompt was matched to (-1 if not reported).
    """
    T = getattr(pred, "transform", None)
    info = getattr(pred, "info", None) or {}
    out = {"found_scale_ratio": float("nan"), "found_angle_error": float("nan"),
           "matched_length": int(info.get("matched_length", -1) or -1)}
    if T is not None and hasattr(T, "scale") and info.get("alignment") not in (None, "none"):
        out["found_scale_ratio"] = float(T.scale) / case.scale
        if T.dim == 2:
            out["found_angle_error"] = float(np.angle(np.exp(1j * (float(T.angle) - case.angle))))
        elif case.similarity is not None:
            off = Similarity(1.0, T.rotation @ case.similarity.rotation.T)
            out["found_angle_error"] = rotation_angle(off)
    return out


def predict_case(method: Method, model, case: Case):
    """Call ``model.predict`` the way ``method`` says (horizon, oracle goal)."""
    kwargs = {}
    if method.horizon == "demo":
        kwargs["max_steps"] = max(len(case.reference_demo) - case.k, 1)
    if method.oracle_goal:
        kwargs["goal"] = case.goal
    return model.predict(case.prompt, **kwargs)


def run_completion(method: Method, cases: Iterable[Case], *, progress: bool = True,
                   keep: set[str] | None = None, n_shape: int = 100):
    """Complete every case with ``method``. Returns ``(rows, kept)``.

    One model is built and fitted per (shape, reference). ``kept`` maps the ids in ``keep``
    to their predicted positions (for galleries). Exceptions from a case are recorded in
    its row, not raised, so one bad case does not end a long run.
    """
    cases = list(cases)
    fitted: dict[tuple[str, int], tuple[object, float, str]] = {}
    rows, kept = [], {}
    for case in _progress(cases, progress, f"{method.name}"):
        key = (case.shape, case.reference)
        if key not in fitted:
            t0 = time.perf_counter()
            try:
                model = method.make().fit(case.reference_demo)
                fitted[key] = (model, time.perf_counter() - t0, "")
            except Exception as exc:  # noqa: BLE001 - record and go on
                fitted[key] = (None, time.perf_counter() - t0, f"fit: {type(exc).__name__}: {exc}")
        model, fit_s, fit_err = fitted[key]
        row = {"method": method.name, "label": method.display,
               "oracle_goal": method.oracle_goal, **case.meta(), "fit_s": fit_s}
        nan = {m: float("nan") for m in ("E", "shape_error", "endpoint_error", "endpoint_rel")}
        if model is None:
            row.update(nan, n_common=0, steps=0, stop_reason="", time_s=float("nan"),
                       error=fit_err)
            rows.append(row)
            continue
        try:
            t0 = time.perf_counter()
            pred = predict_case(method, model, case)
            row["time_s"] = time.perf_counter() - t0
            row.update(score(case.truth, pred.positions, n_shape, last=case.prompt[-1]))
            row["stop_reason"] = getattr(pred, "stop_reason", "")
            row.update(alignment_columns(pred, case))
            row["error"] = ""
            if keep is not None and case.case_id in keep:
                kept[case.case_id] = np.asarray(pred.positions, dtype=float)
        except Exception as exc:  # noqa: BLE001 - record and go on
            row.update(nan, n_common=0, steps=0, stop_reason="")
            row.setdefault("time_s", float("nan"))
            row["error"] = f"{type(exc).__name__}: {exc}"
        rows.append(row)
    return rows, kept


def tube_records(method: Method, cases: Iterable[Case]) -> list[dict]:
    """What a tube calibration is fitted on (:func:`p2a.uncertainty.fit_calibration`): one
    record per case, its prediction's ``inputs`` (:class:`~p2a.uncertainty.TubeInputs`),
    ``positions`` (H, d), the ``truth`` (n, d), ``shape`` and ``fraction``. One model is fitted
    per (shape, reference). ``ValueError`` if ``method``'s predictions carry no
    ``tube_inputs`` (a predictor is calibratable when its predictions do)."""
    fitted, records = {}, []
    for case in cases:
        key = (case.shape, case.reference)
        if key not in fitted:
            fitted[key] = method.make().fit(case.reference_demo)
        pred = predict_case(method, fitted[key], case)
        inputs = getattr(pred, "tube_inputs", None)
        if inputs is None:
            raise ValueError(f"method {method.name!r}: its predictions carry no tube_inputs, so "
                             "its tube cannot be calibrated")
        records.append({"inputs": inputs, "positions": pred.positions,
                        "truth": case.truth, "shape": case.shape, "fraction": case.fraction})
    return records


def build_library(method: Method, demos: dict[str, np.ndarray]):
    """A :class:`p2a.SkillLibrary` holding one skill per entry of ``demos``."""
    from p2a.skills.library import SkillLibrary

    lib = SkillLibrary(model=method.library)
    for name, demo in demos.items():
        lib.add(name, demo)
    return lib


def run_classification(method: Method, library, cases: Iterable[Case], *,
                       progress: bool = True) -> list[dict]:
    """Classify every case's prompt with ``library``; the right answer is ``case.shape``."""
    rows = []
    for case in _progress(list(cases), progress, f"{method.name} classify"):
        row = {"method": method.name, "label": method.display, **case.meta(),
               "library_size": len(library.names)}
        try:
            t0 = time.perf_counter()
            c = library.classify(case.prompt)
            row["time_s"] = time.perf_counter() - t0
            scores = dict(c.scores)
            ranked = sorted(scores, key=lambda n: scores[n])
            # top-1: the best-fitting skill, whether or not the open-set rule lets it commit
            row.update(predicted=c.best, correct=bool(c.best == case.shape),
                       committed=bool(c.committed), unknown=bool(c.unknown),
                       rank=ranked.index(case.shape) + 1 if case.shape in ranked else -1,
                       p_true=float(c.probabilities.get(case.shape, float("nan"))),
                       ambiguous=bool(c.ambiguous), error="")
        except Exception as exc:  # noqa: BLE001 - record and go on
            row.update(predicted="", correct=False, rank=-1, p_true=float("nan"),
                       ambiguous=False, error=f"{type(exc).__name__}: {exc}")
            row.setdefault("time_s", float("nan"))
        rows.append(row)
    return rows
