"""The GP model set: independent exact GPs, one per output, in GPyTorch, plus a cached
predictor for rollouts.

GPyTorch owns the model, the kernels and hyperparameter training (exact marginal log
likelihood, MAP under the model's priors). For the default kernel (RBF, one lengthscale per
output) :mod:`p2a.gp.mll` computes that same likelihood with its gradient in closed form (3.7 ms
per evaluation for a 200-sample demo, against 22 ms through GPyTorch's autograd, 2-core
Xeon); any other kernel trains through GPyTorch's MLL. Rollouts call the model once per
step, and one GPyTorch call costs about a millisecond whatever its size, so
:class:`CachedPredictor` keeps the Cholesky factor and weights from fit time and evaluates
ARD RBF / Matérn kernels in NumPy (one kernel evaluation serves every output when their
hyperparameters are tied, as in the paper). Other kernels fall back to evaluating the
GPyTorch kernel module. Both paths agree with GPyTorch's posterior to 1e-9 in float64
(tests/gp/test_gp.py).
"""

from __future__ import annotations

import gpytorch
import numpy as np
import torch

from p2a.config import plain
from p2a.gp.cached import CachedPredictor, _blocks, _sq_dist, input_spacing
from p2a.gp.experts import parse_local_experts
from p2a.gp.kernels import _IndependentExactGP, make_kernel
from p2a.gp.mll import NotPositiveDefinite, RBFMarginalLikelihood
from p2a.gp.training import SINGLE_THREAD_BELOW, TrainSettings, _torch_threads, flush_denormals
from p2a.validation import positive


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
        # one nearest-neighbour query serves both; outside flush_denormals: scipy's cKDTree
        # crashes on repeated inputs with denormals flushed (Omniglot paths that pause)
        median = self._prior_median(X) if raw_state is None else None
        with flush_denormals():
            if raw_state is None:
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
            from p2a.gp.experts import LocalExperts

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
