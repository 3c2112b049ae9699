"""Fast posterior means and variances from cached Cholesky factors.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from p2a.gp.threads import serial_blas


def _blocks(n: int, size: int | None, count: int = 4) -> np.ndarray:
    """Indices of ``count`` evenly spread runs of consecutive points, ``size`` in all (all
    ``n`` if fewer). Runs, not a stride: a strided subset of a demonstration's windows is
    sparser than the data, and the likelihood then prefers lengthscales too long for it."""
    if size is None or n <= size:
        return np.arange(n)
    run = max(size // count, 2)
    starts = np.round(np.linspace(0, n - run, count)).astype(int)
    return np.unique((starts[:, None] + np.arange(run)[None, :]).ravel())
def input_spacing(X: np.ndarray) -> float:
    """Median distance from each input (N, D) to its nearest other input: the scale the
    lengthscale prior is measured in (for a demonstration's windows, about one step)."""
    from scipy.spatial import cKDTree

    d, _ = cKDTree(X).query(X, k=2)
    d = d[:, 1]
    d = d[d > 0]
    return float(np.median(d)) if len(d) else 1.0
def _sq_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared distances (len(a), len(b)) from explicit differences (scipy's cdist, in C):
    the expansion |a|² + |b|² − 2ab loses ~1e-8 in sqrt(d²) near d = 0, which Matérn ν = ½
    shows."""
    from scipy.spatial.distance import cdist

    return cdist(a, b, "sqeuclidean")
class CachedPredictor:
    """Posterior mean and latent variance of m independent GPs from cached factors.

    ``X`` (N, D) training inputs, ``Y`` (N, m) targets, ``lengthscale`` (m, D),
    ``outputscale`` (m,), ``noise`` (m,) σn². ``kind`` is ``("rbf", None)``, ``("matern", nu)``
    or ``("module", kernel_fn)`` where ``kernel_fn(A, B) -> (m, len(A), len(B))``.

    >>> X = np.random.default_rng(0).random((20, 3)); Y = np.sin(X[:, :2])
    >>> p = CachedPredictor(X, Y, np.ones((2, 3)), np.ones(2), np.full(2, 0.01), ("rbf", None))
    >>> mean, var = p.predict(X[:2]); mean.shape, var.shape, p.tied
    ((2, 2), (2, 2), True)
    """

    def __init__(self, X, Y, lengthscale, outputscale, noise, kind, *, lapack_inverse: bool = False):
        self._lapack_inverse = lapack_inverse
        self.X = np.asarray(X, dtype=np.float64)
        self.Y = np.asarray(Y, dtype=np.float64)
        self.lengthscale = np.asarray(lengthscale, dtype=np.float64)
        self.outputscale = np.asarray(outputscale, dtype=np.float64)
        self.noise = np.asarray(noise, dtype=np.float64)
        self.kind = kind
        m = self.Y.shape[1]
        rows = np.column_stack([self.lengthscale, self.outputscale, self.noise])
        if not (np.isfinite(self.X).all() and np.isfinite(self.Y).all() and np.isfinite(rows).all()):
            raise ValueError("CachedPredictor inputs, targets or hyperparameters contain NaN or inf")
        self.tied = kind[0] != "module" and bool(np.all(rows == rows[0]))
        groups = [list(range(m))] if self.tied else [[j] for j in range(m)]
        self.groups = []
        self._iso = False
        with serial_blas(len(self.X)):   # p2a.gp.threads: a small problem waits for no core
            for g in groups:
                j = g[0]
                K = self._kernel(self.X, self.X, j) + self.noise[j] * np.eye(len(self.X))
                # finite (checked above), so the factorisations need not scan for NaN and inf
                L = scipy.linalg.cholesky(K, lower=True, check_finite=False)
                alpha = scipy.linalg.cho_solve((L, True), self.Y[:, g], check_finite=False)
                self.groups.append((g, j, L, alpha))
            if kind[0] != "module":
                self._prepare_fast_path()

    def _prepare_fast_path(self) -> None:
        """Single-input fast path (rollouts): per group the scaled inputs, L⁻¹ and weights,
        stacked so one set of array operations serves every group.

        RBF with one lengthscale per group (no ARD: GeoGP's default) gets more: |x − X|²
        expanded into one BLAS product serves every group, and the mean's weights σf² α are
        stacked as rows (G, N) (untied: each group one output) or kept (N, m) (tied). The
        expansion's cancellation near d = 0 is harmless to exp(−d²/2ℓ²); the Matérn kernels
        take √d², which it would spoil (see _sq_dist), so they keep the differences."""
        js = [g[1] for g in self.groups]
        self._ls = self.lengthscale[js][:, None, :]                              # (G, 1, D)
        self._Linv = np.stack([self._triangular_inverse(L) for _, _, L, _ in self.groups])  # (G, N, N)
        self._alpha = [a for _, _, _, a in self.groups]
        self._sf2 = self.outputscale[js]
        self._share = self._sf2 / (self._sf2 + self.noise[js])  # σf² / (σf² + σn²), (G,)
        self._cols = [g for g, _, _, _ in self.groups]
        self._group_of = np.empty(self.Y.shape[1], dtype=int)       # output -> its group
        for gi, cols in enumerate(self._cols):
            self._group_of[cols] = gi
        ls = self._ls[:, 0, :]
        self._iso = (self.kind[0] == "rbf" and bool(np.all(ls == ls[:, :1]))
                     and bool(np.all(ls > 0)))
        if not self._iso:   # the explicit differences' scaled inputs, (G, N, D)
            self._Xs = self.X[None, :, :] / self._ls
            return
        self._inv_ls2 = (1.0 / ls[:, 0] ** 2)[:, None]                            # (G, 1)
        self._half_inv_ls2 = -0.5 * self._inv_ls2
        self._X_sq = np.einsum("nd,nd->n", self.X, self.X)                        # (N,)
        single = all(len(cols) == 1 for cols in self._cols)
        self._order = np.array([c[0] for c in self._cols]) if single else None
        self._w = (np.stack([self._sf2[i] * a[:, 0] for i, a in enumerate(self._alpha)])
                   if single else self._sf2[0] * self._alpha[0])

    def _triangular_inverse(self, L: np.ndarray) -> np.ndarray:
        """L⁻¹ of a lower Cholesky factor. With ``lapack_inverse`` by LAPACK's trtri (the
        local experts': the many small solves against the identity cost 70× as much as one
        trtri each on this machine's OpenBLAS; equal to 1e-13, not to the bit, so the single
        exact GP keeps the solve)."""
        if self._lapack_inverse:
            inv, info = scipy.linalg.lapack.dtrtri(L, lower=1)
            if info == 0:
                return np.tril(inv)
        return scipy.linalg.solve_triangular(L, np.eye(len(L)), lower=True, check_finite=False)

    def arrays(self) -> list[np.ndarray]:
        """Every array this predictor holds (its memory: ``sum(a.nbytes for a in ...)``)."""
        out = [self.X, self.Y] + [a for g in self.groups for a in (g[2], g[3])]
        for name in ("_Xs", "_Linv", "_X_sq", "_w"):
            a = getattr(self, name, None)
            if isinstance(a, np.ndarray):
                out.append(a)
        return out

    def _from_d2(self, d2: np.ndarray) -> np.ndarray:
        kind, nu = self.kind
        if kind == "rbf":
            return np.exp(-0.5 * d2)
        d = np.sqrt(d2)
        if nu == 0.5:
            return np.exp(-d)
        if nu == 1.5:
            return (1 + np.sqrt(3) * d) * np.exp(-np.sqrt(3) * d)
        return (1 + np.sqrt(5) * d + 5.0 / 3.0 * d2) * np.exp(-np.sqrt(5) * d)

    def _kernel(self, A, B, j):
        if self.kind[0] == "module":
            return self.kind[1](A, B)[j]
        ls = self.lengthscale[j]
        return self.outputscale[j] * self._from_d2(_sq_dist(A / ls, B / ls))

    def predict(self, Xs) -> tuple[np.ndarray, np.ndarray]:
        """``Xs`` (n, D) -> posterior mean (n, m) and latent variance (n, m)."""
        with serial_blas(len(self.X)):
            return self._predict(np.atleast_2d(np.asarray(Xs, dtype=np.float64)))

    def _predict(self, Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n, m = len(Xs), self.Y.shape[1]
        mean, var = np.empty((n, m)), np.empty((n, m))
        d2 = _sq_dist(Xs, self.X) if self._iso else None     # one for all groups when it can
        for gi, (g, j, L, alpha) in enumerate(self.groups):
            if d2 is None:
                ks = self._kernel(Xs, self.X, j)
            else:
                ks = self.outputscale[j] * self._from_d2(d2 * self._inv_ls2[gi, 0])
            mean[:, g] = ks @ alpha
            v = scipy.linalg.solve_triangular(L, ks.T, lower=True, check_finite=False)
            prior = self.outputscale[j] if self.kind[0] != "module" else np.diag(
                self._kernel(Xs, Xs, j))
            var[:, g] = np.maximum(prior - (v * v).sum(0), 0.0)[:, None]
        return mean, var

    def predict_one(self, x) -> tuple[np.ndarray, np.ndarray]:
        """One input ``x`` (D,) -> mean (m,) and latent variance (m,): the rollout path, a few
        array operations whatever the number of outputs."""
        mean, var, _ = self.predict_one_nearest(x)
        return mean, var

    def predict_one_nearest(self, x) -> tuple[np.ndarray, np.ndarray, int]:
        """:meth:`predict_one` plus the index of the training input most similar to ``x``
        under the (first output's) kernel: where in the training data the input lies."""
        mean, nearest, k = self._mean_one(x)
        if self.kind[0] == "module":
            _, var = self.predict(np.asarray(x)[None, :])
            return mean, var[0], nearest
        v = np.matmul(self._Linv, k[:, :, None])[:, :, 0]   # batched BLAS gemv, not einsum's loop
        pv = np.maximum(self._sf2 - np.einsum("gi,gi->g", v, v), 0.0)
        var = np.empty(self.Y.shape[1])
        for gi, cols in enumerate(self._cols):
            var[cols] = pv[gi]
        return mean, var, nearest

    def stepper(self, phase: int | None = None) -> CachedPredictor:
        """A rollout's view (see :class:`p2a.gp.experts.ExpertStepper`): this predictor holds no
        per-rollout state, so it is its own (``phase`` is not needed: every window is in it)."""
        return self

    def variance(self, inputs) -> np.ndarray:
        """Latent variances (n, m) of a rollout's inputs (n, D), all at once."""
        return self.predict(inputs)[1]

    def mean_one_nearest(self, x) -> tuple[np.ndarray, int]:
        """The posterior mean (m,) at one input ``x`` (D,) and the nearest training input's
        index, without the variance: a rollout step, whose variances are then computed for
        all its inputs at once by :meth:`predict` (one triangular solve instead of a
        memory-bound N×N product per step)."""
        if self._iso:   # the rollout's hot loop: a handful of array operations
            e, nearest = self._iso_weights(x)
            return self._iso_mean(e), nearest
        mean, nearest, _ = self._mean_one(x)
        return mean, nearest

    def mean_doubt_nearest(self, x) -> tuple[np.ndarray, np.ndarray, int]:
        """:meth:`mean_one_nearest` plus each output's *doubt* (m,): the latent variance ÷
        the prior variance of the GP conditioned on the training input nearest ``x`` alone,
        1 − σf² e² / (σf² + σn²) with e = k(x, x_nearest) / σf²: σn² ÷ (σf² + σn²) on a
        training input (about 0.001 for GeoGP's defaults), 1 far from all of them (where the
        mean falls back to the prior's). Conditioning on all the data can only lower the
        variance, so it bounds the full GP's latent variance ÷ σf² from above; it costs
        O(N), not the O(N²) solve of the full one.
        A kernel module (``kind`` "module") gets the full GP's ratio."""
        if self._iso:
            e, nearest = self._iso_weights(x)
            return self._iso_mean(e), self._one_point_doubt(e[:, nearest]), nearest
        if self.kind[0] == "module":
            mean, var, nearest = self.predict_one_nearest(x)
            x2 = np.asarray(x, dtype=np.float64)[None, :]
            prior = np.array([self._kernel(x2, x2, j)[0, 0] for j in range(self.Y.shape[1])])
            return mean, np.clip(var / prior, 0.0, 1.0), nearest
        mean, nearest, k = self._mean_one(x)
        return mean, self._one_point_doubt(k.max(axis=1) / self._sf2), nearest

    def _one_point_doubt(self, e: np.ndarray) -> np.ndarray:
        """Per output (m,), from each group's largest normalised kernel value ``e`` (G,)."""
        return (1.0 - self._share * e * e)[self._group_of]     # in [0, 1]: share < 1, e ≤ 1

    def _iso_weights(self, x) -> tuple[np.ndarray, int]:
        """exp(−|x − X_n|² / 2ℓ_g²) (G, N) and the nearest training input (isotropic RBF)."""
        base = self._expanded_sq_dist(x)
        nearest = int(base.argmin())       # the nearest under every group's lengthscale
        np.maximum(base, 0.0, out=base)
        return np.exp(base[None, :] * self._half_inv_ls2), nearest

    def _iso_mean(self, e: np.ndarray) -> np.ndarray:
        if self._order is None:                                              # tied
            return e[0] @ self._w
        mean = np.empty(len(self._order))
        mean[self._order] = np.einsum("gn,gn->g", e, self._w)
        return mean

    def _expanded_sq_dist(self, x) -> np.ndarray:
        """|x − X_n|² (N,) as |X_n|² − 2 X_n·x + |x|² (isotropic RBF only; may dip below 0
        by rounding)."""
        base = self._X_sq - 2.0 * (self.X @ x)
        base += float(x @ x)
        return base

    def _mean_one(self, x):
        if self.kind[0] == "module":
            mean, _ = self.predict(np.asarray(x)[None, :])
            return mean[0], int(np.argmax(self._kernel(np.asarray(x)[None, :], self.X, 0))), None
        if self._iso:
            e, nearest = self._iso_weights(x)
            return self._iso_mean(e), nearest, self._sf2[:, None] * e
        diff = self._Xs - x[None, None, :] / self._ls
        k = self._sf2[:, None] * self._from_d2(np.einsum("gnd,gnd->gn", diff, diff))  # (G, N)
        mean = np.empty(self.Y.shape[1])
        for gi, cols in enumerate(self._cols):
            mean[cols] = k[gi] @ self._alpha[gi]
        return mean, int(np.argmax(k[0])), k


class StackedPredictors:
    """The rollout step of several isotropic-RBF :class:`CachedPredictor` s at once, one
    window each (a skill's renditions rolled out together, :mod:`p2a.model.batched`): their
    fast-path arrays stacked on a leading axis, each predictor's training inputs padded to the
    longest (a padded input is infinitely far: its kernel weight is exactly 0) and its groups
    spread to one per output (a tied group repeated, untied groups in output order). Each
    answer is the one :meth:`CachedPredictor.mean_doubt_nearest` gives, to rounding.

    >>> X = np.random.default_rng(0).random((20, 3)); Y = np.sin(X[:, :2])
    >>> ps = [CachedPredictor(X[:n], Y[:n], np.ones((2, 3)), np.ones(2), np.full(2, 0.01), ("rbf", None))
    ...       for n in (20, 14)]
    >>> mean, doubt, nearest = StackedPredictors(ps).mean_doubt_nearest(X[:2])
    >>> np.allclose(mean[1], ps[1].mean_one_nearest(X[1])[0]), nearest.tolist()
    (True, [0, 1])
    """

    def __init__(self, predictors: list[CachedPredictor]):
        if not all(self.stackable(p) for p in predictors):
            raise ValueError("only isotropic-RBF CachedPredictors stack (CachedPredictor._iso)")
        m = predictors[0].Y.shape[1]
        self.predictors = list(predictors)

        def per_output(p, a):   # a group's rows (G, ...) -> one row per output (m, ...)
            return np.repeat(a, m, axis=0) if p._order is None else a[np.argsort(p._order)]

        ps = self.predictors
        self.X = _padded([p.X for p in ps], 0.0)                                     # (L, N, D)
        self.X_sq = _padded([p._X_sq for p in ps], np.inf)                           # (L, N)
        self.half_inv_ls2 = np.stack([per_output(p, p._half_inv_ls2) for p in ps])   # (L, m, 1)
        weights = [p._w if p._order is None else per_output(p, p._w).T for p in ps]  # (N, m)
        self.weights = _padded(weights, 0.0).transpose(0, 2, 1)[..., None]          # (L, m, N, 1)
        self.share = np.stack([per_output(p, p._share) for p in ps])                # (L, m)
        self.index = np.arange(len(ps))

    @staticmethod
    def stackable(p) -> bool:
        """Whether ``p`` is a :class:`CachedPredictor` on the isotropic-RBF fast path."""
        return isinstance(p, CachedPredictor) and p._iso

    def mean_doubt_nearest(self, X: np.ndarray, doubt: bool = True) -> tuple:
        """One input a predictor, ``X`` (L, D) -> the posterior means (L, m), each one's
        largest doubt over the outputs (L,) (None without ``doubt``) and the nearest training
        inputs (L,)."""
        base = np.matmul(self.X, X[:, :, None])[:, :, 0]                             # (L, N)
        base *= -2.0
        base += self.X_sq
        base += np.einsum("ld,ld->l", X, X)[:, None]
        nearest = base.argmin(axis=1)
        np.maximum(base, 0.0, out=base)
        e = np.exp(base[:, None, :] * self.half_inv_ls2)                             # (L, m, N)
        mean = np.matmul(e[:, :, None, :], self.weights)[:, :, 0, 0]                 # (L, m)
        if not doubt:
            return mean, None, nearest
        near = e[self.index, :, nearest]                                             # (L, m)
        t = self.share * near
        t *= near
        return mean, np.max(1.0 - t, axis=1), nearest


def _padded(rows: list[np.ndarray], fill: float) -> np.ndarray:
    """Arrays of one shape but their first axis, stacked on a new first axis and padded with
    ``fill`` to the longest."""
    n = max(len(r) for r in rows)
    out = np.full((len(rows), n, *rows[0].shape[1:]), fill)
    for i, r in enumerate(rows):
        out[i, :len(r)] = r
    return out
