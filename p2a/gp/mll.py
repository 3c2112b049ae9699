"""GPyTorch's exact marginal log likelihood for the default kernel, with its gradient in
closed form: the training fast path of :class:`p2a.gp.model_set.GPModelSet`.

Training a one-shot GeoGP calls the likelihood and its gradient a dozen times. Through
``gpytorch.mlls.ExactMarginalLogLikelihood`` each call costs about 22 ms for a 200-sample demo
on a 2-core CPU (3 outputs × 190 windows), while its Cholesky factor takes 0.4 ms: the rest is
autograd through the Cholesky factor and through the kernel's broadcast lengthscale (4 ms of
kernel backward alone). GPyTorch has no cheaper path for this, so this module computes the
same quantity for an RBF kernel with one lengthscale per output (the default, ``ard: false``)
with the textbook gradient ∂ log p(y)/∂θ = ½ tr((ααᵀ − K⁻¹) ∂K/∂θ), α = K⁻¹y (Rasmussen &
Williams, *Gaussian Processes for Machine Learning*, 2006, eq. 5.9). The hyperparameters
still come from GPyTorch's modules (their constraints and priors, through autograd on the
few scalars), so the value and gradient equal GPyTorch's to round-off (tests/gp/test_mll.py)
and the optimiser takes the same steps. Any other kernel trains through GPyTorch's MLL.

    >>> import gpytorch, torch
    >>> x = torch.linspace(0, 1, 20, dtype=torch.float64)[:, None].expand(2, 20, 1)
    >>> y = torch.stack([torch.sin(6 * x[0, :, 0]), torch.cos(6 * x[0, :, 0])])
    >>> lik = gpytorch.likelihoods.GaussianLikelihood(batch_shape=torch.Size([2])).double()
    >>> class GP(gpytorch.models.ExactGP):
    ...     def __init__(self):
    ...         super().__init__(x, y, lik)
    ...         self.mean_module = gpytorch.means.ZeroMean(batch_shape=torch.Size([2]))
    ...         self.covar_module = gpytorch.kernels.ScaleKernel(
    ...             gpytorch.kernels.RBFKernel(batch_shape=torch.Size([2])), batch_shape=torch.Size([2]))
    ...     def forward(self, z):
    ...         return gpytorch.distributions.MultivariateNormal(self.mean_module(z), self.covar_module(z))
    >>> model = GP().double()
    >>> fast = RBFMarginalLikelihood(model, (x[0] - x[0].mT) ** 2)   # squared distances
    >>> reference = gpytorch.mlls.ExactMarginalLogLikelihood(lik, model)(model(x), y)
    >>> bool(torch.allclose(fast(), reference, rtol=1e-12))
    True
"""

from __future__ import annotations

import math

import gpytorch
import torch


class NotPositiveDefinite(RuntimeError):
    """The covariance lost positive definiteness; train through GPyTorch's MLL instead (its
    Cholesky adds jitter)."""


class _RBFLogDensity(torch.autograd.Function):
    """log N(y_j; 0, s_j exp(−D²/(2ℓ_j²)) + σ_j² I) per output j, (m,), from lengthscale ℓ,
    outputscale s, noise σ² (each (m,)), squared distances D² (n, n) and targets y (m, n);
    backward in closed form."""

    @staticmethod
    def forward(ctx, lengthscale, outputscale, noise, d2, y):
        # exp below −708 returns subnormals or 0 at a tenth of the speed; entries that small
        # (< 1e-304) change no sum of this covariance, so the exponent stops at −700
        K = torch.mul(d2, (-0.5 / lengthscale ** 2)[:, None, None]).clamp_min_(-700.0).exp_()
        K.mul_(outputscale[:, None, None]).diagonal(dim1=-2, dim2=-1).add_(noise[:, None])
        L, info = torch.linalg.cholesky_ex(K)
        if bool(info.any()):
            raise NotPositiveDefinite("the training covariance is not positive definite")
        alpha = torch.cholesky_solve(y.unsqueeze(-1), L).squeeze(-1)
        half_logdet = torch.log(torch.diagonal(L, dim1=-2, dim2=-1)).sum(-1)
        ctx.save_for_backward(lengthscale, outputscale, noise, d2, K, L, alpha)
        return -0.5 * (y * alpha).sum(-1) - half_logdet - 0.5 * y.shape[-1] * math.log(2 * math.pi)

    @staticmethod
    def backward(ctx, grad):
        # few passes over the (m, n, n) arrays, which is where the time goes: V = K⁻¹ − ααᵀ
        # (the gradient is −½ tr(V ∂K/∂θ)), then V ⊙ K once, reduced by BLAS; E = (K − σ²I)/s
        lengthscale, outputscale, noise, d2, K, L, alpha = ctx.saved_tensors
        m = K.shape[0]
        # cholesky_inverse returns column-major matrices; V is symmetric, so its transpose is
        # the same matrix laid out row-major, and the flat views below copy nothing
        V = torch.cholesky_inverse(L).mT.addcmul_(alpha.unsqueeze(-1), alpha.unsqueeze(-2),
                                                  value=-1.0)
        trace_v = torch.diagonal(V, dim1=-2, dim2=-1).sum(-1)            # ∂K/∂σ² = I
        VK = V.mul_(K).view(m, -1)
        d_noise = -0.5 * trace_v
        d_outputscale = -0.5 * (VK.sum(-1) - noise * trace_v) / outputscale   # ∂K/∂s = E
        d_lengthscale = -0.5 * (VK @ d2.reshape(-1)) / lengthscale ** 3   # ∂K/∂ℓ = s E D²/ℓ³
        return grad * d_lengthscale, grad * d_outputscale, grad * d_noise, None, None


class RBFMarginalLikelihood:
    """``ExactMarginalLogLikelihood(likelihood, model)(model(x), y)`` — log evidence plus the
    model's log priors, ÷ n, one per output (m,) — for an :class:`p2a.gp`-style batched
    ExactGP (zero mean, ``ScaleKernel(RBFKernel)`` with one lengthscale per output, Gaussian
    likelihood), computed from the training inputs' squared distances ``d2`` (n, n), which
    stay fixed during training (:func:`p2a.gp.cached._sq_dist`)."""

    def __init__(self, model, d2):
        self.model = model
        self.d2 = torch.as_tensor(d2, dtype=torch.float64)
        self.y = model.train_targets
        # GPyTorch walks every submodule to list them; they stay the same during training
        self.priors = [(module, prior, closure) for _, module, prior, closure, _ in model.named_priors()]

    @staticmethod
    def applies(model) -> bool:
        """True for the model this fast path computes exactly; anything else (ARD, other
        kernels, active dimensions, priors on anything but the lengthscale) keeps GPyTorch."""
        covar = getattr(model, "covar_module", None)
        base = getattr(covar, "base_kernel", None)
        m = model.train_targets.shape[0] if model.train_targets.dim() == 2 else 0
        return (type(covar) is gpytorch.kernels.ScaleKernel
                and type(base) is gpytorch.kernels.RBFKernel
                and type(model.mean_module) is gpytorch.means.ZeroMean
                and type(model.likelihood) is gpytorch.likelihoods.GaussianLikelihood
                and base.active_dims is None and m > 0
                and tuple(base.lengthscale.shape) == (m, 1, 1)
                and tuple(covar.outputscale.shape) == (m,)
                and tuple(model.likelihood.noise.shape) == (m, 1)
                and not list(model.added_loss_terms())
                and all(name.endswith("lengthscale_prior") for name, *_ in model.named_priors()))

    def __call__(self) -> torch.Tensor:
        model = self.model
        m = self.y.shape[0]
        res = _RBFLogDensity.apply(model.covar_module.base_kernel.lengthscale.reshape(m),
                                   model.covar_module.outputscale.reshape(m),
                                   model.likelihood.noise.reshape(m), self.d2, self.y)
        for module, prior, closure in self.priors:   # as GPyTorch adds them
            term = prior.log_prob(closure(module))
            res = res + term.view(*term.shape[:res.ndim], -1).sum(dim=-1)
        return res / self.y.shape[-1]


__all__ = ["RBFMarginalLikelihood", "NotPositiveDefinite"]
