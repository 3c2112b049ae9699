"""Local GP experts along a long demonstration: exact GPs on overlapping runs of its windows.

An exact GP on N training windows costs O(N³) to fit and O(N²) memory (three outputs: a
10 000-sample demo would hold 2.4 GB in Cholesky factors alone). A demonstration is a
sequence, and a rollout at step h only ever needs the few training windows near the phase
it has reached, so the long demo is cut into overlapping runs of ``size`` windows
(``overlap`` shared with the next run) and each run gets its own exact GP with the shared
hyperparameters (learned once on the whole demo, :class:`p2a.gp.training.TrainSettings`). Fitting is
O(N·size²), memory O(N·size). This is the mixture-of-local-experts idea of the authors'
public prototype, with hard assignment.

A rollout holds one expert at a time (:meth:`LocalExperts.stepper`): it starts with the
expert around the place the alignment matched the prompt's end to (else the training window
nearest to its first input), and moves to the neighbouring
expert once its nearest training window lies deeper inside that one. It never jumps further:
a long demo repeats itself (loops, letters), and a window-based state cannot tell which
repeat it is on, so the phase is tracked instead of looked up.

>>> rng = np.random.default_rng(0)
>>> X = np.cumsum(rng.normal(size=(900, 3)), axis=0) / 10; Y = np.c_[np.sin(X[:, 0]), X[:, 1]]
>>> ex = LocalExperts(X, Y, np.ones((2, 3)), np.ones(2), np.full(2, 1e-3), ("rbf", None),
...                   size=300, overlap=100)
>>> len(ex.experts), ex.ranges[-1]
(4, (600, 900))
>>> mean, var = ex.predict(X[:5]); mean.shape, var.shape
((5, 2), (5, 2))
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from p2a.config import plain
from p2a.validation import positive_int


def check_layout(size, overlap, name: str = "local_experts") -> tuple[int, int]:
    """``size`` and ``overlap`` as ints: runs of at least 4 windows, sharing fewer than half."""
    size = positive_int(size, f"{name}.size", minimum=4)
    overlap = positive_int(overlap, f"{name}.overlap")
    if overlap >= size // 2:
        raise ValueError(f"{name}.overlap must be below half its size, got overlap={overlap}, "
                         f"size={size}")
    return size, overlap


def expert_ranges(n: int, size: int, overlap: int) -> list[tuple[int, int]]:
    """Start/stop indices of overlapping runs of ``size`` covering ``range(n)``; consecutive
    runs share ``overlap`` indices (the last run is shifted back to end at n)."""
    if n <= size:
        return [(0, n)]
    stride = size - overlap
    starts = list(range(0, n - size, stride)) + [n - size]
    return [(s, s + size) for s in starts]


class LocalExperts:
    """Exact GPs (:class:`p2a.gp.cached.CachedPredictor`) on overlapping runs of the training
    windows ``X`` (N, D) / ``Y`` (N, m), in demonstration order; the hyperparameters and
    ``kind`` are those of :class:`~p2a.gp.cached.CachedPredictor`. Same interface for predictions
    (``predict``, ``predict_one``, ``predict_one_nearest``, ``stepper``)."""

    def __init__(self, X, Y, lengthscale, outputscale, noise, kind, size: int = 400,
                 overlap: int = 100):
        from p2a.gp.cached import CachedPredictor

        self.size, self.overlap = check_layout(size, overlap)
        self.X = np.asarray(X, dtype=np.float64)
        self.Y = np.asarray(Y, dtype=np.float64)
        self.ranges = expert_ranges(len(self.X), self.size, self.overlap)
        self.experts = [CachedPredictor(self.X[s:e], self.Y[s:e], lengthscale, outputscale,
                                        noise, kind, lapack_inverse=True) for s, e in self.ranges]
        self.noise = np.asarray(noise, dtype=np.float64)
        self._scale = np.asarray(lengthscale, dtype=np.float64)[0]
        self._tree = cKDTree(self.X / self._scale)
        self._centres = np.array([(s + e - 1) / 2 for s, e in self.ranges])

    def nearest(self, Xs) -> np.ndarray:
        """Index of the nearest training window (first output's lengthscales) per input."""
        return self._tree.query(np.atleast_2d(Xs) / self._scale)[1]

    def expert_of(self, index) -> np.ndarray:
        """The expert in which training window ``index`` lies deepest (nearest its centre)."""
        return np.abs(np.asarray(index)[..., None] - self._centres).argmin(axis=-1)

    def predict(self, Xs) -> tuple[np.ndarray, np.ndarray]:
        """``Xs`` (n, D) -> mean (n, m) and latent variance (n, m), each input answered by
        the expert around its nearest training window."""
        Xs = np.atleast_2d(np.asarray(Xs, dtype=np.float64))
        return self.predict_with(Xs, self.expert_of(self.nearest(Xs)))

    def predict_with(self, Xs, experts) -> tuple[np.ndarray, np.ndarray]:
        """Like :meth:`predict`, input i answered by expert ``experts[i]``."""
        m = self.Y.shape[1]
        mean, var = np.empty((len(Xs), m)), np.empty((len(Xs), m))
        experts = np.asarray(experts, int)
        for e in np.unique(experts):
            rows = experts == e
            mean[rows], var[rows] = self.experts[e].predict(Xs[rows])
        return mean, var

    def predict_one_nearest(self, x) -> tuple[np.ndarray, np.ndarray, int]:
        e = int(self.expert_of(self.nearest(x)[0]))
        mean, var, j = self.experts[e].predict_one_nearest(x)
        return mean, var, self.ranges[e][0] + j

    def predict_one(self, x) -> tuple[np.ndarray, np.ndarray]:
        mean, var, _ = self.predict_one_nearest(x)
        return mean, var

    def stepper(self, phase: int | None = None) -> ExpertStepper:
        """A fresh rollout's view: one expert at a time, phase tracked (module docstring).
        ``phase``: the training window the rollout starts at, where known (the alignment's
        matched end); None: the one nearest the first input."""
        return ExpertStepper(self, phase)


class ExpertStepper:
    """One rollout through :class:`LocalExperts`: :meth:`mean_one_nearest` per step, then
    :meth:`variance` for all the steps' inputs at once (each by the expert that stepped it)."""

    def __init__(self, experts: LocalExperts, phase: int | None = None):
        self.experts = experts
        self.current: int | None = None
        if phase is not None:   # the matched place, not the nearest window: a repeat is nearer at times
            self.current = int(experts.expert_of(min(max(int(phase), 0), len(experts.X) - 1)))
        self.used: list[int] = []

    def mean_one_nearest(self, x) -> tuple[np.ndarray, int]:
        mean, j = self._expert(x).mean_one_nearest(x)
        return mean, self._advance(j)

    def mean_doubt_nearest(self, x) -> tuple[np.ndarray, np.ndarray, int]:
        """:meth:`mean_one_nearest` plus the stepping expert's doubt (see
        :meth:`p2a.gp.cached.CachedPredictor.mean_doubt_nearest`)."""
        mean, doubt, j = self._expert(x).mean_doubt_nearest(x)
        return mean, doubt, self._advance(j)

    def _expert(self, x):
        ex = self.experts
        if self.current is None:
            self.current = int(ex.expert_of(ex.nearest(x)[0]))
        return ex.experts[self.current]

    def _advance(self, j: int) -> int:
        """Record the step by the current expert, whose nearest window was its ``j``-th;
        returns that window's index in the whole demo and hands over when it is time."""
        ex = self.experts
        index = ex.ranges[self.current][0] + j
        self.used.append(self.current)
        deeper = int(ex.expert_of(index))
        if abs(deeper - self.current) == 1:  # into the overlap, past its middle: hand over
            self.current = deeper
        return index

    def variance(self, inputs) -> np.ndarray:
        inputs = np.atleast_2d(np.asarray(inputs, dtype=np.float64))
        return self.experts.predict_with(inputs, self.used[:len(inputs)])[1]




def parse_local_experts(spec) -> dict | None:
    """``local_experts``: None (always one exact GP) or ``{above, size, overlap}``: above
    ``above`` training windows, exact GPs on overlapping runs (:mod:`p2a.gp.experts`)."""
    spec = plain(spec)
    if spec in (None, False):
        return None
    if not isinstance(spec, dict):
        raise ValueError(f"local_experts must be None or a mapping with above/size/overlap, "
                         f"got {spec!r}")
    unknown = sorted(set(spec) - {"above", "size", "overlap"})
    if unknown:
        raise ValueError(f"unknown local_experts keys {unknown}; known: above, size, overlap")
    size, overlap = check_layout(spec.get("size", 400), spec.get("overlap", 100))
    return {"above": positive_int(spec.get("above", 1500), "local_experts.above"),
            "size": size, "overlap": overlap}


__all__ = ["LocalExperts", "ExpertStepper", "expert_ranges", "check_layout", "parse_local_experts"]
