"""The GP model set: independent exact GPs, one per output, in GPyTorch, plus a cached
predictor for rollouts.

GPyTorch owns the model, the kernels and hyperparameter training (exact marginal log
likelihood, MAP under the model's priors). For the default kernel (RBF, one lengthscale per
output) :mod:`p2a.mll` computes that same likelihood with its gradient in closed form (3.7 ms
per evaluation for a 200-sample demo, against 22 ms through GPyTorch's autograd, 2-core
Xeon); any other kernel trains through GPyTorch's MLL. Rollouts call the model once per
step, and one GPyTorch call costs about a millisecond whatever its size (DESIGN.md, speed
facts), so :class:`CachedPredictor` keeps the Cholesky factor and weights from fit time and
evaluates ARD RBF / Matérn kernels in NumPy (one kernel evaluation serves every output when
their hyperparameters are tied, as in the paper). Other kernels fall back to evaluating the
GPyTorch kernel module. Both paths agree with GPyTorch's posterior to 1e-9 in float64
(tests/test_gp.py).
"""

from __future__ import annotations

import contextlib
import copy
from dataclasses import dataclass

import gpytorch
import numpy as np
import scipy.linalg
import torch

from p2a.config import plain
from p2a.mll import NotPositiveDefinite, RBFMarginalLikelihood
from p2a.validation import positive, positive_int

KERNELS = {
    "rbf": (gpytorch.kernels.RBFKernel, {}),
    "matern52": (gpytorch.kernels.MaternKernel, {"nu": 2.5}),
    "matern32": (gpytorch.kernels.MaternKernel, {"nu": 1.5}),
    "matern12": (gpytorch.kernels.MaternKernel, {"nu": 0.5}),
}


def make_kernel(spec, ard_num_dims: int, batch_shape: torch.Size) -> gpytorch.kernels.Kernel:
    """Base kernel (no output scale) from ``"rbf"``, ``"matern52"``, ``{"name": ...}`` or a
    Hydra ``{"_target_": "gpytorch.kernels.SomeKernel", ...}`` node. ARD over the inputs
    unless the node says otherwise."""
    spec = plain(spec)
    if isinstance(spec, gpytorch.kernels.Kernel):
        return copy.deepcopy(spec)
    if isinstance(spec, str):
        spec = {"name": spec}
    if not isinstance(spec, dict):
        raise ValueError(f"kernel must be a name, a dict or a gpytorch Kernel, got {spec!r}")
    if "_target_" in spec:
        import hydra.utils
        node = dict(spec)
        node.setdefault("ard_num_dims", ard_num_dims)
        node.setdefault("batch_shape", batch_shape)
        try:
            kernel = hydra.utils.instantiate(node)
        except Exception as exc:
            raise ValueError(f"cannot build kernel {spec['_target_']!r}: {exc}") from None
        if not isinstance(kernel, gpytorch.kernels.Kernel):
            raise ValueError(f"{spec['_target_']!r} is not a gpytorch Kernel")
        return kernel
    name = spec.get("name")
    if name not in KERNELS:
        raise ValueError(f"unknown kernel {name!r}; known: {sorted(KERNELS)} or a _target_ node")
    cls, kw = KERNELS[name]
    return cls(ard_num_dims=ard_num_dims, batch_shape=batch_shape, **kw)


class _IndependentExactGP(gpytorch.models.ExactGP):
    """One batched ExactGP: batch dimension = output index (m independent GPs)."""

    def __init__(self, x, y, likelihood, kernel, m):
        super().__init__(x, y, likelihood)
        self.mean_module = gpytorch.means.ZeroMean(batch_shape=torch.Size([m]))
        self.covar_module = gpytorch.kernels.ScaleKernel(kernel, batch_shape=torch.Size([m]))

    def forward(self, x):
        return gpytorch.distributions.MultivariateNormal(self.mean_module(x), self.covar_module(x))


@dataclass
class TrainSettings:
    """Hyperparameter training by exact marginal log likelihood (type-II maximum a posteriori).

    The defaults are what ``GeoGP()`` uses. A one-shot fit sees a single demonstration, so
    left to itself the likelihood interpolates it (noise at its floor, lengthscales drifting
    off); ``lengthscale_prior`` puts a log-normal prior on every lengthscale, centred on
    that many times the median nearest-neighbour distance between training inputs (the
    spacing the data actually has) with log-std ``prior_sigma``; None leaves it unregularised.
    The hyperparameters are learned on at most ``subset`` training points in a few evenly
    spread runs (the GP is then conditioned on all of them), which keeps the fit fast for
    long demonstrations.
    """

    optimizer: str = "lbfgs"     # "adam" | "lbfgs"
    iterations: int = 10
    lr: float = 1.0
    noise_floor: float = 1e-3    # lower bound on σn² (standardised targets): robustness off the demo
    subset: int | None = 400     # most training points used to learn the hyperparameters
    lengthscale_prior: float | None = 6.0   # prior median ℓ / median nearest-neighbour distance
    prior_sigma: float = 0.25    # log-std of the lengthscale prior

    def __post_init__(self):
        if self.optimizer not in ("adam", "lbfgs"):
            raise ValueError(f"optimizer must be 'adam' or 'lbfgs', got {self.optimizer!r}")
        self.iterations = positive_int(self.iterations, "train iterations")
        self.lr = positive(self.lr, "train lr")
        self.noise_floor = positive(self.noise_floor, "noise_floor")
        if self.subset is not None:
            self.subset = positive_int(self.subset, "train subset", minimum=2)
        if self.lengthscale_prior is not None:
            self.lengthscale_prior = positive(self.lengthscale_prior, "lengthscale_prior")
        self.prior_sigma = positive(self.prior_sigma, "prior_sigma")

    @classmethod
    def parse(cls, spec) -> TrainSettings | None:
        spec = plain(spec)
        if spec in (None, False):
            return None
        if spec is True:
            return cls()
        if isinstance(spec, dict):
            spec = dict(spec)
            if not spec.pop("enabled", True):
                return None
            try:
                return cls(**spec)
            except TypeError as exc:
                raise ValueError(f"bad train settings: {exc}") from None
        raise ValueError(f"train must be a bool or a dict, got {spec!r}")


# Below this many training points the likelihood's tensors are so small that torch's
# intra-op threads cost more than they give: a 190-point fit takes 88 ms on one thread and
# 170 ms on two (2-core CPU); at 400 points two threads are 20 % faster. That is for
# GPyTorch's MLL; the closed-form path (p2a.mll) trains on one thread whatever the size: a
# 1000-sample fit (400 training windows) took 0.64 s on one and 1.2–1.35 s on two (2-core
# Xeon, median of 5).
SINGLE_THREAD_BELOW = 300


@contextlib.contextmanager
def _torch_threads(n: int):
    """Run the block with ``n`` torch intra-op threads, then restore the previous count."""
    before = torch.get_num_threads()
    if n != before:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        if n != before:
            torch.set_num_threads(before)


@contextlib.contextmanager
def flush_denormals():
    """Run the block with subnormal floats read and written as zero on this thread, then
    restore the default (torch.set_flush_denormal sets the CPU's FTZ/DAZ bits, so NumPy and
    SciPy code on this thread obeys them too). A demonstration's far-apart windows give
    kernel entries and Cholesky factors below 1e-308, where float arithmetic is up to 20×
    slower: a 1000-sample fit took 2.3 s instead of 0.55 s (2-core Xeon), with the same
    hyperparameters. Values that small change no sum of these matrices. A caller who had
    turned flushing on keeps it on."""
    was_on = float(torch.tensor(1e-310, dtype=torch.float64) * 1.0) == 0.0   # no getter
    supported = torch.set_flush_denormal(True)
    try:
        yield
    finally:
        if supported and not was_on:
            torch.set_flush_denormal(False)


def parse_local_experts(spec) -> dict | None:
    """``local_experts``: None (always one exact GP) or ``{above, size, overlap}``: above
    ``above`` training windows, exact GPs on overlapping runs (:mod:`p2a.experts`)."""
    spec = plain(spec)
    if spec in (None, False):
        return None
    if not isinstance(spec, dict):
        raise ValueError(f"local_experts must be None or a mapping with above/size/overlap, "
                         f"got {spec!r}")
    unknown = sorted(set(spec) - {"above", "size", "overlap"})
    if unknown:
        raise ValueError(f"unknown local_experts keys {unknown}; known: above, size, overlap")
    from p2a.experts import check_layout

    size, overlap = check_layout(spec.get("size", 400), spec.get("overlap", 100))
    return {"above": positive_int(spec.get("above", 1500), "local_experts.above"),
            "size": size, "overlap": overlap}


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
        for g in groups:
            j = g[0]
            K = self._kernel(self.X, self.X, j) + self.noise[j] * np.eye(len(self.X))
            # finite (checked above), so the factorisations need not scan for NaN and inf
            L = scipy.linalg.cholesky(K, lower=True, check_finite=False)
            alpha = scipy.linalg.cho_solve((L, True), self.Y[:, g], check_finite=False)
            self.groups.append((g, j, L, alpha))
        self._iso = False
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
        Xs = np.atleast_2d(np.asarray(Xs, dtype=np.float64))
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
        """A rollout's view (see :class:`p2a.experts.ExpertStepper`): this predictor holds no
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


class GPModelSet:
    """m independent exact GPs (one per output) sharing inputs, built on GPyTorch.

    Hyperparameters (ℓ, σf², σn²) are fixed at the given values unless ``train`` asks for
    exact-marginal-likelihood training (:class:`TrainSettings`; it then starts from the
    lengthscale prior's median when there is one). ``ard``: one lengthscale per input
    dimension, else one per output. ``standardise`` rescales each target to zero mean and
    unit variance before the GP sees it (predictions come back in the original units).

    >>> X = np.random.default_rng(0).random((30, 4)); Y = np.c_[X.sum(1), X[:, 0], -X[:, 1]]
    >>> gp = GPModelSet().fit(X, Y)
    >>> mean, var = gp.predict(X[:5]); mean.shape
    (5, 3)
    """

    def __init__(self, kernel="rbf", lengthscale: float = 1.0, outputscale: float = 1.0,
                 noise: float = 0.01, train=None, standardise: bool = False, ard: bool = True,
                 local_experts=None):
        self.kernel_spec = plain(kernel)
        self.local_experts = parse_local_experts(local_experts)
        self.ard = bool(ard)
        self.lengthscale = positive(lengthscale, "lengthscale")
        self.outputscale = positive(outputscale, "outputscale")
        self.noise = positive(noise, "noise")
        self.train_settings = TrainSettings.parse(train)
        self.standardise = bool(standardise)
        self.model = None
        self.likelihood = None
        self.predictor = None

    # ------------------------------------------------------------------ fitting
    def fit(self, X, Y, raw_state: dict | None = None) -> GPModelSet:
        """Fit on inputs ``X`` (N, D) and targets ``Y`` (N, m). ``raw_state`` (as from
        :meth:`raw_state`) restores trained hyperparameters bit for bit instead of training."""
        X = np.asarray(X, dtype=np.float64)
        Y = np.asarray(Y, dtype=np.float64)
        if X.ndim != 2 or Y.ndim != 2 or len(X) != len(Y) or len(X) < 2:
            raise ValueError(f"GP inputs (N, D) and targets (N, m) with N >= 2 expected, got "
                             f"{X.shape} and {Y.shape}")
        if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Y))):
            raise ValueError("GP inputs or targets contain NaN or inf")
        m = Y.shape[1]
        if self.standardise:
            self.y_mean = Y.mean(0)
            self.y_scale = Y.std(0)
            self.y_scale = np.where(self.y_scale > 1e-12, self.y_scale, 1.0)
        else:
            self.y_mean, self.y_scale = np.zeros(m), np.ones(m)
        Yn = (Y - self.y_mean) / self.y_scale
        tx = torch.as_tensor(X, dtype=torch.float64).expand(m, *X.shape).contiguous()
        ty = torch.as_tensor(Yn.T.copy(), dtype=torch.float64)
        model, likelihood = self._model(tx, ty)
        if raw_state is not None:
            try:
                model.load_state_dict(raw_state)
            except (RuntimeError, KeyError) as exc:
                raise ValueError(f"stored GP state does not fit this model: {exc}") from None
        with flush_denormals():
            if raw_state is None:
                median = self._prior_median(X)   # one nearest-neighbour query serves both
                self._initialise(model, likelihood, median)
                if self.train_settings is not None:
                    self._train(model, X, Yn, median)
            model.eval()
            likelihood.eval()
            self.X, self.Yn = X, Yn
            self.model, self.likelihood = model, likelihood
            self.predictor = self._build_predictor()
        return self

    def _model(self, tx, ty, prior=None):
        m = ty.shape[0]
        floor = self.train_settings.noise_floor if self.train_settings else 1e-8
        likelihood = gpytorch.likelihoods.GaussianLikelihood(
            batch_shape=torch.Size([m]), noise_constraint=gpytorch.constraints.GreaterThan(floor))
        kernel = make_kernel(self.kernel_spec, tx.shape[-1] if self.ard else None, torch.Size([m]))
        if prior is not None and getattr(kernel, "has_lengthscale", False):
            kernel.register_prior("lengthscale_prior", prior, lambda k: k.lengthscale,
                                  lambda k, v: k._set_lengthscale(v))
        model = _IndependentExactGP(tx, ty, likelihood, kernel, m).double()
        likelihood.double()
        return model, likelihood

    def _prior_median(self, X) -> float | None:
        s = self.train_settings
        if s is None or s.lengthscale_prior is None:
            return None
        return s.lengthscale_prior * input_spacing(X)

    def _initialise(self, model, likelihood, median: float | None):
        m = model.train_targets.shape[0]
        base = model.covar_module.base_kernel
        start = median or self.lengthscale
        if getattr(base, "has_lengthscale", False):
            base.lengthscale = torch.full_like(base.lengthscale, start)
        model.covar_module.outputscale = torch.full((m,), self.outputscale, dtype=torch.float64)
        floor = self.train_settings.noise_floor if self.train_settings else 1e-8
        likelihood.noise = torch.full((m, 1), max(self.noise, floor * 1.0001), dtype=torch.float64)

    def _train(self, model, X, Yn, median: float | None):
        """MAP hyperparameters on an evenly spaced subset of the data, copied into ``model``
        (which is conditioned on all of it and carries no prior, so checkpoints stay plain)."""
        s = self.train_settings
        idx = _blocks(len(X), s.subset)
        m = Yn.shape[1]
        tx = torch.as_tensor(X[idx], dtype=torch.float64).expand(m, len(idx), X.shape[1]).contiguous()
        ty = torch.as_tensor(Yn[idx].T.copy(), dtype=torch.float64)
        prior = None if median is None else gpytorch.priors.LogNormalPrior(
            torch.tensor(float(np.log(median)), dtype=torch.float64),
            torch.tensor(s.prior_sigma, dtype=torch.float64))
        sub, likelihood = self._model(tx, ty, prior)
        sub.load_state_dict(model.state_dict(), strict=False)
        sub.train()
        likelihood.train()
        mll = gpytorch.mlls.ExactMarginalLogLikelihood(likelihood, sub)
        objectives = [(lambda: mll(sub(tx), ty),
                       1 if len(idx) < SINGLE_THREAD_BELOW else torch.get_num_threads())]
        if RBFMarginalLikelihood.applies(sub):   # the same MLL, its gradient in closed form
            objectives.insert(0, (RBFMarginalLikelihood(sub, _sq_dist(X[idx], X[idx])), 1))
        for objective, threads in objectives:
            try:
                with gpytorch.settings.max_cholesky_size(10**6), _torch_threads(threads):
                    self._maximise(list(sub.parameters()), objective)
                break
            except NotPositiveDefinite:   # start again through GPyTorch (it adds jitter)
                sub.load_state_dict(model.state_dict(), strict=False)
        learned = {k: v.detach() for k, v in sub.named_parameters()}
        with torch.no_grad():
            for k, v in model.named_parameters():
                v.copy_(learned[k])

    def _maximise(self, params: list, objective) -> None:
        """Run the configured optimiser on ``params`` (the likelihood is a submodule of the
        ExactGP, so they include its noise) to maximise ``objective()`` summed over outputs."""
        s = self.train_settings
        if s.optimizer == "adam":
            opt = torch.optim.Adam(params, lr=s.lr)
            for _ in range(s.iterations):
                opt.zero_grad()
                loss = -objective().sum()
                loss.backward()
                opt.step()
            return
        opt = torch.optim.LBFGS(params, lr=s.lr, max_iter=s.iterations,
                                line_search_fn="strong_wolfe")

        def closure():
            opt.zero_grad()
            loss = -objective().sum()
            loss.backward()
            return loss

        opt.step(closure)

    def _build_predictor(self) -> CachedPredictor:
        base = self.model.covar_module.base_kernel
        hp = self.hyperparameters()
        m = self.Yn.shape[1]
        if type(base) is gpytorch.kernels.RBFKernel:
            kind = ("rbf", None)
        elif type(base) is gpytorch.kernels.MaternKernel:
            kind = ("matern", float(base.nu))
        else:
            covar = self.model.covar_module

            def kernel_fn(A, B):
                with torch.no_grad():
                    a = torch.as_tensor(A, dtype=torch.float64).expand(m, *A.shape)
                    b = torch.as_tensor(B, dtype=torch.float64).expand(m, *B.shape)
                    return covar(a, b).to_dense().numpy()

            kind = ("module", kernel_fn)
        ls = np.broadcast_to(hp.get("lengthscale", np.ones((m, 1))), (m, self.X.shape[1]))
        ex = self.local_experts
        if ex is not None and len(self.X) > ex["above"]:
            from p2a.experts import LocalExperts

            return LocalExperts(self.X, self.Yn, ls, hp["outputscale"], hp["noise"], kind,
                                ex["size"], ex["overlap"])
        return CachedPredictor(self.X, self.Yn, ls, hp["outputscale"], hp["noise"], kind)

    # ------------------------------------------------------------------ hyperparameters
    def hyperparameters(self) -> dict[str, np.ndarray]:
        """Current values: ``lengthscale`` (m, D) if the kernel has one, ``outputscale`` (m,),
        ``noise`` (m,) σn²."""
        self._require_fit()
        base = self.model.covar_module.base_kernel
        out = {"outputscale": self.model.covar_module.outputscale.detach().numpy().reshape(-1),
               "noise": self.likelihood.noise.detach().numpy().reshape(-1)}
        if getattr(base, "has_lengthscale", False):
            ls = base.lengthscale.detach().numpy()
            out["lengthscale"] = ls.reshape(ls.shape[0], -1)
        return out

    def raw_state(self) -> dict:
        """The model's raw (unconstrained) parameters, for checkpoints."""
        self._require_fit()
        return {k: v.detach().clone() for k, v in self.model.state_dict().items()}

    @property
    def noise_variance(self) -> np.ndarray:
        """σn² per output, in the GP's (possibly standardised) units."""
        return self.predictor.noise

    # ------------------------------------------------------------------ prediction
    def _require_fit(self):
        if self.model is None:
            raise ValueError("the GP model set is not fitted yet: call fit first")

    def predict(self, Xs, model_units: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean (n, m) and latent variance (n, m) at ``Xs`` (n, D), cached path.
        ``model_units=True`` returns them in the standardised units the GP works in."""
        self._require_fit()
        mean, var = self.predictor.predict(Xs)
        if model_units:
            return mean, var
        return mean * self.y_scale + self.y_mean, var * self.y_scale ** 2

    def predict_gpytorch(self, Xs) -> tuple[np.ndarray, np.ndarray]:
        """The same through GPyTorch's own posterior (slow; the reference for tests)."""
        self._require_fit()
        m = self.Yn.shape[1]
        Xs = np.atleast_2d(np.asarray(Xs, dtype=np.float64))
        x = torch.as_tensor(Xs).expand(m, *Xs.shape)
        with torch.no_grad(), gpytorch.settings.max_cholesky_size(10**6), \
                gpytorch.settings.fast_pred_var(False), gpytorch.settings.skip_posterior_variances(False):
            post = self.model(x)
            mean = post.mean.numpy().T
            var = post.variance.numpy().T
        return mean * self.y_scale + self.y_mean, var * self.y_scale ** 2

    def log_marginal_likelihood(self) -> float:
        """Exact log marginal likelihood of the (standardised) targets, summed over outputs."""
        self._require_fit()
        self.model.train()
        self.likelihood.train()
        try:
            with torch.no_grad(), gpytorch.settings.max_cholesky_size(10**6):
                mll = gpytorch.mlls.ExactMarginalLogLikelihood(self.likelihood, self.model)
                x, y = self.model.train_inputs[0], self.model.train_targets
                n = y.shape[-1]
                return float(mll(self.model(x), y).sum()) * n  # gpytorch divides by n
        finally:
            self.model.eval()
            self.likelihood.eval()
