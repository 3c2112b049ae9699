"""Few-shot skills: K renditions of one skill, and one continuation from all of them.

A :class:`~p2a.model.geogp.GeoGP` fitted on a list of renditions holds one one-rendition model per
rendition. Each predicts the prompt's rest on its own (its own alignment, rollout and stop);
:func:`combine` weighs them by how well each rendition explains the prompt — a softmax over
−(score_k − min score) / ``temperature``, the alignment's scale-free misfit that the library
also ranks skills by — and averages the continuations sample by sample, each resampled to the
weighted mean length by the fraction of its own length. The spread between the weighted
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

__all__ = ["check_renditions", "combine", "rendition_calibration", "rendition_weights"]

#: a rendition of weight at most this adds nothing to :func:`combine` (its rollout is not needed)
KEEP_WEIGHT = 1e-3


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

    fitted = sorted((int(n.rsplit("_", 1)[1]), n) for n in bundled_calibrations()
                    if n.startswith(name + "_") and n.rsplit("_", 1)[1].isdigit())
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


def _at_fractions(path: np.ndarray, n: int) -> np.ndarray:
    """``path`` (H + 1, m), row 0 the start, resampled to the n rows at fractions 1/n … 1 of
    its length in samples."""
    H = len(path) - 1
    t = np.arange(1, n + 1) / n * H
    idx = np.arange(H + 1)
    return np.stack([np.interp(t, idx, path[:, j]) for j in range(path.shape[1])], axis=1)


def combine(preds: list[Prediction | None], prompt: np.ndarray, temperature: float,
            calibration=None, *, scores=None) -> Prediction:
    """One :class:`Prediction` from the renditions' own predictions of ``prompt``: weighted
    by :func:`rendition_weights` of their alignment scores at ``temperature``; the transform
    and alignment details are the best rendition's, the tube's ``calibration`` the one given
    (None: the best rendition's); ``info`` adds ``rendition_weights``, ``rendition`` (the best
    one, 0-based) and ``between_std`` (H,), the renditions' spread about the mean. Converged
    only if every rendition that carries weight above 1 % converged. ``scores``: the
    renditions' alignment scores (default: each prediction's ``info["score"]``); with them,
    a prediction of weight at most :data:`KEEP_WEIGHT` (never the best) may be None."""
    scores = [p.info["score"] for p in preds] if scores is None else scores
    w = rendition_weights(scores, temperature)
    best = int(np.argmax(w))
    keep = [k for k in range(len(preds)) if w[k] > KEEP_WEIGHT and preds[k].steps]
    if not keep:
        return preds[best]
    wk = w[keep] / w[keep].sum()
    n = max(1, int(round(float(np.dot(wk, [preds[k].steps for k in keep])))))
    start = prompt[-1]
    paths = np.stack([_at_fractions(np.vstack([start, preds[k].positions]), n) for k in keep])
    stds = np.stack([_at_fractions(np.vstack([preds[k].std[:1], preds[k].std]), n) for k in keep])
    mean = np.einsum("k,knd->nd", wk, paths)
    between = np.einsum("k,kn->n", wk, np.sum((paths - mean) ** 2, axis=2))   # (n,) squared
    own = np.stack([_at_fractions(np.r_[0.0, preds[k].tube_inputs.spread][:, None], n)[:, 0]
                    for k in keep]) if preds[best].tube_inputs is not None else None
    reason = "converged" if all(preds[k].stop_reason == "converged" for k in keep if w[k] > 0.01) \
        else "max_steps"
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
