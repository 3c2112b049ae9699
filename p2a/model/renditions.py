"""Few-shot skills: K renditions of one skill, and one continuation from all of them.

A :class:`~p2a.model.geogp.GeoGP` fitted on a list of renditions holds one one-rendition model per
rendition. Each predicts the prompt's rest on its own (its own alignment, rollout and stop);
:func:`combine` weighs them by how well each rendition explains the prompt — a softmax over
−(score_k − min score) / ``temperature``, the alignment's scale-free misfit that the library
also ranks skills by — and averages the continuations sample by sample on one time axis:
each rendition's expected length (its demo's samples left after the matched prefix, at the
prompt's pace) is mapped onto their weighted mean, and a rendition that has ended stays at
its end. That axis is known before the rollouts, so the combination is causal: a prediction
capped at n samples begins the uncapped one exactly (the takeover starts the arm on such a
head while the rest is computed). The spread between the weighted
continuations at each sample is the variability between renditions; the tube
(:mod:`p2a.uncertainty`) then reads the GP's own spread and that variability together.

>>> from p2a import GeoGP
>>> from p2a.datasets.demos import load_demo
>>> from p2a.geometry import Similarity
>>> s = load_demo("s")
>>> three = [s, Similarity(0.8, 0.3, [0.1, 0.0]).apply(s[::2]), s[5:] * 1.2]   # any placement, pace
>>> model = GeoGP().fit(three)
>>> len(model.renditions), model.predict(s[:90]).positions.shape[1]
(3, 2)
"""

from __future__ import annotations

import functools

import numpy as np

from p2a.prediction import Prediction
from p2a.uncertainty import TubeInputs
from p2a.validation import as_trajectory

__all__ = ["check_renditions", "combine", "expected_steps", "rendition_calibration", "rendition_weights",
           "rollout_caps", "tempo_misfit", "tempo_profile", "time_axis"]

#: a rendition of weight at most this adds nothing to :func:`combine` (its rollout is not needed)
KEEP_WEIGHT = 1e-3
#: a rendition of weight above this counts: the combination converges, and ends, with it
COUNT_WEIGHT = 0.01
#: sample times at which :func:`tempo_misfit` compares two tempo profiles
TEMPO_POINTS = 50


def rendition_calibration(spec, k: int):
    """The tube calibration for a skill of ``k`` renditions: for a bundled name ``n``, the
    one fitted at the largest K ≤ k (``n_<K>``, e.g. ``few_shot_3``), else ``n`` itself; a
    dict or :class:`~p2a.uncertainty.TubeCalibration` as given."""
    from p2a.uncertainty import load_calibration

    if isinstance(spec, str):
        return _bundled_for(spec, int(k))
    return load_calibration(spec)


@functools.lru_cache(maxsize=32)
def _bundled_for(name: str, k: int):
    """The bundled calibration :func:`rendition_calibration` picks for a name (read once: a
    file read per prediction would cost more than combining the renditions)."""
    from p2a.uncertainty import bundled_calibrations, load_calibration

    # ``<name>_<K>`` only: few_shot_repeat_3 is not a few_shot calibration
    fitted = sorted((int(n[len(name) + 1:]), n) for n in bundled_calibrations()
                    if n.startswith(name + "_") and n[len(name) + 1:].isdigit())
    below = [n for K, n in fitted if K <= k]
    return load_calibration(below[-1] if below else name)


def check_renditions(renditions, min_len: int) -> list[np.ndarray]:
    """Each rendition as a float64 (T_k, d) array of at least ``min_len`` samples, all of one
    d; ``ValueError`` naming the first bad rendition (1-based)."""
    out = []
    for i, r in enumerate(renditions, start=1):
        name = f"rendition {i} of {len(renditions)}"
        a = as_trajectory(r, name, min_len=1)
        if len(a) < min_len:
            raise ValueError(f"{name} is too short: {len(a)} samples, the model needs at least {min_len}")
        if out and a.shape[1] != out[0].shape[1]:
            raise ValueError(f"{name} is {a.shape[1]}-D, rendition 1 is {out[0].shape[1]}-D: "
                             "all renditions of a skill have one dimension")
        out.append(a)
    return out


def rendition_weights(scores, temperature: float) -> np.ndarray:
    """Softmax weights (K,) over −(score − min) / temperature.

    >>> rendition_weights([0.01, 0.02, 0.5], 0.01).round(3).tolist()
    [0.731, 0.269, 0.0]
    """
    e = np.asarray(scores, float)
    z = np.exp(-(e - e.min()) / float(temperature))
    return z / z.sum()


def tempo_profile(path, points: int = TEMPO_POINTS) -> np.ndarray:
    """The share of ``path``'s (n, d) arc length covered at each of ``points`` evenly spaced
    shares of its samples (points,), from 0 to 1: how the path spends its time, whatever its
    placement, size and sample count (all zeros for a path that does not move).

    >>> tempo_profile(np.c_[[0.0, 1, 2, 3, 4], np.zeros(5)], 5).tolist()      # steady
    [0.0, 0.25, 0.5, 0.75, 1.0]
    >>> tempo_profile(np.c_[[0.0, 0.5, 1, 2.5, 4], np.zeros(5)], 5).tolist()  # slow start
    [0.0, 0.125, 0.25, 0.625, 1.0]
    """
    from p2a.geometry.paths import arc_length

    path = np.asarray(path, float)
    if len(path) < 2:
        return np.zeros(points)
    s = arc_length(path)
    share = s / s[-1] if s[-1] > 0 else np.zeros_like(s)
    return np.interp(np.linspace(0.0, 1.0, points), np.linspace(0.0, 1.0, len(path)), share)


def tempo_misfit(prompt, matched) -> float:
    """How differently a ``prompt`` (k, d) and a rendition's matched prefix ``matched``
    (L, d) spend their time: the mean absolute difference of their :func:`tempo_profile`,
    in [0, 1]; 0 when one is the other moved, turned or scaled, and about 0 when one keeps
    every n-th sample of the other.

    The alignment matches shapes by arc length and reads the prompt's tempo only as its
    sample count (the pace prior), so on a featureless prompt — a straight stroke — every
    rendition fits it alike, while renditions that started faster or slower place its end
    at different shares of the skill. The tempo profile tells them apart.

    >>> line = np.c_[np.linspace(0, 1, 40) ** 2, np.zeros(40)]     # starts slowly
    >>> round(tempo_misfit(2 * line[:30], line[:30]), 6), round(tempo_misfit(line, line[::-1]), 3)
    (0.0, 0.326)
    """
    return float(np.mean(np.abs(tempo_profile(prompt) - tempo_profile(matched))))


def _warped(path: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``path`` (H + 1, m), row 0 the start, read at the sample times ``t`` (n,), each clipped
    to its last row (a rendition that has ended stays at its end)."""
    idx = np.arange(len(path))
    t = np.minimum(t, len(path) - 1)
    return np.stack([np.interp(t, idx, path[:, j]) for j in range(path.shape[1])], axis=1)


def expected_steps(remaining, paces) -> np.ndarray:
    """Each rendition's expected continuation length (K,), in prompt samples: the demo
    samples left after its matched prefix (``remaining``) at the prompt's pace (``paces``,
    prompt samples per demo sample), at least 1. Known once the renditions are aligned, so
    the combined time axis (:func:`combine`) does not depend on where the rollouts stop."""
    return np.maximum(np.asarray(remaining, float) * np.asarray(paces, float), 1.0)


def time_axis(expected, weights) -> float:
    """N, the combination's length in expected samples (:func:`combine`): the mean of the
    renditions' ``expected`` lengths over those of weight above :data:`KEEP_WEIGHT`, weighted
    by ``weights`` renormalised over them. Combined sample h reads rendition k at h · e_k / N."""
    e, w = np.asarray(expected, float), np.asarray(weights, float)
    kept = w > KEEP_WEIGHT
    return float(np.dot(w[kept] / w[kept].sum(), e[kept]))


def rollout_caps(max_steps: int, expected, weights) -> list[int]:
    """The rollout length each rendition needs so that :func:`combine` can give ``max_steps``
    samples exactly as the uncapped combination begins (on :func:`time_axis`)."""
    n = time_axis(expected, weights)
    return [int(np.ceil(max_steps * ek / n)) + 1 for ek in np.asarray(expected, float)]


def combine(preds: list[Prediction | None], prompt: np.ndarray, temperature: float,
            calibration=None, *, scores=None, expected=None,
            max_steps: int | None = None) -> Prediction:
    """One :class:`Prediction` from the renditions' own predictions of ``prompt``: weighted
    by :func:`rendition_weights` of their scores at ``temperature``; the transform
    and alignment details are the best rendition's, the tube's ``calibration`` the one given
    (None: the best rendition's); ``info`` adds ``rendition_weights``, ``rendition`` (the best
    one, 0-based) and ``between_std`` (H,), the renditions' spread about the mean. Converged
    only if every rendition of weight above 1 % converged (else max_steps or phase_end). ``scores``: what the
    renditions are weighed by (``GeoGP.predict`` passes each alignment score plus
    ``tempo_weight`` × its :func:`tempo_misfit`; default: each prediction's ``info["score"]``);
    with them, a prediction of weight at most :data:`KEEP_WEIGHT` (never the best) may be None.

    The continuations are put on one time axis before they are averaged: rendition k's
    ``expected`` length e_k (:func:`expected_steps`; default: its own length) is mapped onto
    their weighted mean N, so combined sample h reads it at h · e_k / N, and a rendition that
    has ended stays at its end. The combination ends once every rendition of weight above 1 %
    has ended, after at most ``max_steps`` samples. Its first n samples depend only on the
    renditions' first samples, so a prediction capped at n (each rendition rolled out to
    :func:`rollout_caps`) begins the uncapped one exactly. Empty predictions are held out
    of the mean; where every rendition that counts is empty, the skill has ended (:func:`_ended`)."""
    scores = [p.info["score"] for p in preds] if scores is None else scores
    w = rendition_weights(scores, temperature)
    best = int(np.argmax(w))
    keep = [k for k in range(len(preds)) if w[k] > KEEP_WEIGHT and preds[k].steps]
    if not any(w[k] > COUNT_WEIGHT or k == best for k in keep):
        return _ended(preds[best], best, w, calibration)
    wk = w[keep] / w[keep].sum()
    steps = np.array([preds[k].steps for k in keep], float)
    if expected is None:
        e, N = steps, float(np.dot(wk, steps))
    else:   # the axis the rollout caps were read on, whichever rollouts came out empty
        e, N = np.asarray(expected, float)[keep], time_axis(expected, w)
    ends = steps * N / e                                  # where each rendition ends, combined
    counts = (w[keep] > COUNT_WEIGHT) | (np.array(keep) == best)
    n = max(1, int(np.ceil(ends[counts].max() - 1e-9)))
    n = n if max_steps is None else min(n, int(max_steps))
    t = np.arange(1, n + 1)[None, :] * (e / N)[:, None]   # (kept, n) each rendition's time
    start = prompt[-1]
    paths = np.stack([_warped(np.vstack([start, preds[k].positions]), t[j])
                      for j, k in enumerate(keep)])
    stds = np.stack([_warped(np.vstack([preds[k].std[:1], preds[k].std]), t[j])
                     for j, k in enumerate(keep)])
    mean = np.einsum("k,knd->nd", wk, paths)
    between = np.einsum("k,kn->n", wk, np.sum((paths - mean) ** 2, axis=2))   # (n,) squared
    own = np.stack([_warped(np.r_[0.0, preds[k].tube_inputs.spread][:, None], t[j])[:, 0]
                    for j, k in enumerate(keep)]) if preds[best].tube_inputs is not None else None
    ended = {preds[k].stop_reason for k in keep if w[k] > COUNT_WEIGHT} - {"converged"}
    reason = "converged" if not ended else "max_steps" if "max_steps" in ended else "phase_end"
    b = preds[best]
    info = dict(b.info)
    info.update(rendition=best, rendition_weights=w.tolist(), between_std=np.sqrt(between))
    inputs = None
    if own is not None:
        P = b.tube_inputs.path_length
        spread = np.sqrt(np.einsum("k,kn->n", wk, own ** 2) + between / P ** 2)
        inputs = TubeInputs.build(prompt, mean, b.tube_inputs.misfit, spread * P)
    info["calibration"] = (calibration or b.calibration).name
    return Prediction(mean, np.einsum("k,knm->nm", wk, stds), reason, b.transform, info, inputs,
                      calibration or b.calibration)


def _ended(b: Prediction, best: int, w: np.ndarray, calibration) -> Prediction:
    """:func:`combine` where no rendition that counts — the best one, or one of weight above
    :data:`COUNT_WEIGHT` — predicted a sample: the renditions that carry the weight say the
    skill has ended, and a continuation of a rendition too light to count would not end with
    them. So the best one's own empty prediction ``b`` (its stop reason), with the
    combination's ``info`` (``between_std`` empty) and the tube ``calibration`` (None: the
    best rendition's)."""
    cal = calibration or b.calibration
    info = dict(b.info)
    info.update(rendition=best, rendition_weights=w.tolist(), between_std=np.zeros(0),
                calibration=None if cal is None else cal.name)
    return Prediction(b.positions.copy(), b.std.copy(), b.stop_reason, b.transform, info,
                      b.tube_inputs, cal)
