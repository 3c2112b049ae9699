"""The exact-prefix study: does a model give its own demonstration back from any moved start?

For each shape of a corpus (:mod:`p2a.datasets.corpus`, or the 3-D :mod:`p2a.datasets.space_corpus`) the model
is fitted on the shape; the prompt is its exact first 30 / 50 / 70 % (by arc length), moved by
a random similarity (rotation — in 3-D a uniformly random one —, log-uniform scale 0.3–3,
shift). Scored: the shape error of the continuation (÷ its path
length) and where the stop lands (distance from the true end ÷ the continuation's length).

Example::

    >>> from p2a import ProcrustesReplay
    >>> from p2a.datasets.corpus import corpus
    >>> rows = exact_prefix_rows(ProcrustesReplay, corpus(kinds="short")[:1], fractions=[0.5])
    >>> rows[0]["shape_error"] < 1e-6
    True
"""

from __future__ import annotations

import time
import zlib

import numpy as np

from p2a.bench.cases import cut_index
from p2a.geometry.paths import path_length
from p2a.geometry.similarity import Similarity
from p2a.metrics import shape_error


def _similarity(seed: int, name: str, fraction: float, dim: int = 2) -> Similarity:
    """The case's random similarity: log-uniform scale 0.3–3, a uniform rotation (an angle in
    the plane, Haar-uniform in SO(3) in space) and a shift in [−1, 1]^d."""
    rng = np.random.default_rng([seed, zlib.crc32(f"{name}/{fraction:g}".encode())])
    scale = float(np.exp(rng.uniform(np.log(0.3), np.log(3.0))))
    if dim == 2:
        return Similarity(scale, float(rng.uniform(-np.pi, np.pi)), rng.uniform(-1.0, 1.0, 2))
    from scipy.spatial.transform import Rotation

    return Similarity(scale, Rotation.random(random_state=rng).as_matrix(), rng.uniform(-1.0, 1.0, 3))


def exact_prefix_rows(make_model, shapes, fractions=(0.3, 0.5, 0.7), seed: int = 0,
                      min_prompt: int = 12, rate: float = 1.0) -> list[dict]:
    """One row per (shape, fraction): ``shape_error``, ``stop_error`` (both ÷ the true
    continuation's path length), ``steps``, ``horizon``, ``stop_reason``, ``fit_s``. With
    ``rate`` ≠ 1 the prompt and its truth are the shape redrawn that many times as fast
    (:func:`p2a.bench.tempo.redrawn`): the same path in 1/rate as many samples."""
    from p2a.bench.tempo import redrawn

    rows = []
    for shape in shapes:
        demo = shape.points
        t0 = time.perf_counter()
        model = make_model().fit(demo)
        fit_s = time.perf_counter() - t0
        drawn = demo if float(rate) == 1.0 else redrawn(demo, rate)
        for f in fractions:
            T = _similarity(seed, shape.name, f, demo.shape[1])
            k = cut_index(drawn, float(f), min_prompt)
            pred = model.predict(T.apply(drawn[:k]))
            truth = T.apply(drawn[k:])
            length = path_length(truth)
            if pred.steps:
                err = shape_error(truth, pred.positions)
                stop = float(np.linalg.norm(pred.positions[-1] - truth[-1]) / length)
            else:
                err = stop = float("nan")
            rows.append({"shape": shape.name, "kind": shape.kind, "half": shape.half,
                         "fraction": float(f), "rate": float(rate), "shape_error": float(err),
                         "stop_error": stop,
                         "steps": pred.steps, "horizon": len(truth),
                         "stop_reason": pred.stop_reason, "fit_s": fit_s})
    return rows


def plot_completion(make_model, shape, fraction: float, path) -> dict:
    """An exact prefix of a planar ``shape`` drawn: the prompt (moved by a fixed, mildly
    turned similarity, so a word stays readable), the model's continuation and the truth;
    returns the case's shape error, steps, horizon and stop reason."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    demo = shape.points
    T = Similarity(1.3, 0.15, np.array([0.1, -0.05]))
    k = cut_index(demo, float(fraction), 12)
    pred = make_model().fit(demo).predict(T.apply(demo[:k]))
    truth = T.apply(demo[k:])
    prompt = T.apply(demo[:k])
    fig, ax = plt.subplots(figsize=(8, 3.2))
    ax.plot(*truth[:, :2].T, color="0.75", lw=3, label="truth (the rest of the demo, moved)")
    ax.plot(*prompt[:, :2].T, color="tab:blue", lw=1.2, label=f"prompt ({100 * fraction:.0f} %)")
    ax.plot(*pred.positions[:, :2].T, color="tab:red", lw=0.9, label="GeoGP continuation")
    err = shape_error(truth, pred.positions) if pred.steps else float("nan")
    ax.set_title(f"{shape.name}: {len(demo)} samples, {pred.steps} predicted of {len(truth)}, "
                 f"shape error {100 * err:.3f} %, {pred.stop_reason}", fontsize=9)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(0, -0.25), ncol=3, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return {"shape": shape.name, "fraction": float(fraction), "shape_error": float(err),
            "steps": pred.steps, "horizon": len(truth), "stop_reason": pred.stop_reason}


def summarise(rows: list[dict]) -> dict:
    """Median and worst shape error, worst stop error, the worst length error (predicted
    samples against the true rest's, relative), and how many rows meet the goals (shape
    error ≤ 2 %, stop within 3 %)."""
    e = np.array([r["shape_error"] for r in rows], float)
    s = np.array([r["stop_error"] for r in rows], float)
    e, s = np.where(np.isfinite(e), e, 1.0), np.where(np.isfinite(s), s, 1.0)
    length = np.array([abs(r["steps"] - r["horizon"]) / max(r["horizon"], 1) for r in rows], float)
    return {"cases": len(rows), "median_shape_error": float(np.median(e)),
            "worst_shape_error": float(e.max()), "worst_stop_error": float(s.max()),
            "worst_length_error": float(length.max()),
            "within_2pct": int(np.sum(e <= 0.02)), "stop_within_3pct": int(np.sum(s <= 0.03))}
