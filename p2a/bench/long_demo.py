"""Long demonstrations: fit and predict time, memory and accuracy against the demo's length.

A long demo is 20 different LASA shapes (each one's first demo, resampled by arc length)
drawn one after another, each starting where the last ended — a page of handwriting, whose
path passes near its own end point and earlier strokes long before it ends. For each
length N the model is fitted, then given the exact first half of the demo, moved by a fixed
similarity, and scored like the exact-prefix study (:mod:`p2a.bench.exact_prefix`). Time is
wall clock without tracing; memory is the peak of the heap traced by tracemalloc over a
second fit + predict (NumPy arrays included; torch's training tensors, a few MB, are not).

    >>> demo = long_demo(1200)
    >>> demo.shape
    (1200, 2)
"""

from __future__ import annotations

import time
import tracemalloc

import numpy as np

from p2a.bench.cases import cut_index
from p2a.datasets import lasa
from p2a.geometry.paths import arc_length_resample
from p2a.geometry.similarity import Similarity
from p2a.metrics import shape_error


def long_demo(n: int, per_shape: int | None = None, shapes: int = 20) -> np.ndarray:
    """(n, 2) metres: ``shapes`` LASA shapes (sorted names, cycled) drawn one after another,
    each ``per_shape`` samples (None: n / shapes)."""
    names = lasa.shape_names()
    if per_shape is None:
        per_shape = int(np.ceil(n / shapes)) + 1
    parts, end, total, i = [], np.zeros(2), 0, 0
    while total < n:
        d = arc_length_resample(lasa.load_shape(names[i % len(names)])[0], per_shape)
        d = d - d[0] + end
        if parts:
            d = d[1:]
        parts.append(d)
        end, total, i = d[-1], total + len(d), i + 1
    return np.vstack(parts)[:n]


def _run(make_model, demo, fraction):
    """Fit, then predict from the moved first ``fraction``: (fit_s, predict_s, pred, truth)."""
    t0 = time.perf_counter()
    model = make_model().fit(demo)
    fit_s = time.perf_counter() - t0
    T = Similarity(1.3, 0.8, np.array([0.5, -0.2]))
    k = cut_index(demo, fraction, 12)
    t0 = time.perf_counter()
    pred = model.predict(T.apply(demo[:k]))
    return fit_s, time.perf_counter() - t0, pred, T.apply(demo[k:])


def long_demo_rows(make_model, lengths, label: str, fraction: float = 0.5) -> list[dict]:
    """One row per length: ``fit_s``, ``predict_s``, ``peak_traced_mib``, ``shape_error``
    (÷ the continuation's path length), ``steps`` and ``horizon``."""
    rows = []
    for n in lengths:
        demo = long_demo(int(n))
        fit_s, predict_s, pred, truth = _run(make_model, demo, fraction)
        tracemalloc.start()
        _run(make_model, demo, fraction)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        rows.append({"model": label, "demo_length": int(n), "fit_s": fit_s,
                     "predict_s": predict_s, "peak_traced_mib": peak / 2**20,
                     "shape_error": float(shape_error(truth, pred.positions)) if pred.steps
                     else float("nan"), "steps": pred.steps, "horizon": len(truth),
                     "stop_reason": pred.stop_reason})
    return rows


def plot_long_demo(rows: list[dict], path) -> None:
    """Time (fit + predict) and peak traced memory against N, one line per model."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5))
    for label in dict.fromkeys(r["model"] for r in rows):
        rs = [r for r in rows if r["model"] == label]
        n = [r["demo_length"] for r in rs]
        axes[0].plot(n, [r["fit_s"] + r["predict_s"] for r in rs], "o-", label=label)
        axes[1].plot(n, [r["peak_traced_mib"] for r in rs], "o-", label=label)
    axes[0].set(xscale="log", yscale="log", xlabel="demo samples N", ylabel="fit + predict (s)",
                title="Time")
    axes[1].set(xscale="log", yscale="log", xlabel="demo samples N", ylabel="peak traced MiB",
                title="Memory")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


__all__ = ["long_demo", "long_demo_rows", "plot_long_demo"]
