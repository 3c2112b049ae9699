"""The closed-form marginal likelihood equals GPyTorch's, and training through it learns the
same hyperparameters."""

import gpytorch
import numpy as np
import pytest
import torch

import p2a.gp.mll as mll_module
from p2a.gp.cached import _sq_dist
from p2a.gp.mll import NotPositiveDefinite, RBFMarginalLikelihood
from p2a.gp.model_set import GPModelSet
from p2a.gp.training import flush_denormals

F64 = torch.float64


def _model(seed: int, n: int = 40, d: int = 5, m: int = 3, ard: bool = False, kernel="rbf",
           prior: bool = True):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, d))
    Y = np.c_[np.sin(X[:, 0]), X[:, 1] * X[:, 2], np.cos(X.sum(1))][:, :m]
    tx = torch.as_tensor(X, dtype=F64).expand(m, n, d).contiguous()
    ty = torch.as_tensor(Y.T.copy(), dtype=F64)
    lp = gpytorch.priors.LogNormalPrior(torch.tensor(0.3, dtype=F64), torch.tensor(0.25, dtype=F64))
    model, likelihood = GPModelSet(kernel=kernel, ard=ard, train=True)._model(
        tx, ty, lp if prior else None)
    with torch.no_grad():   # hyperparameters away from their start values, per output
        model.covar_module.base_kernel.lengthscale = torch.as_tensor(
            rng.uniform(0.3, 3.0, model.covar_module.base_kernel.lengthscale.shape), dtype=F64)
        model.covar_module.outputscale = torch.as_tensor(rng.uniform(0.2, 5.0, m), dtype=F64)
        likelihood.noise = torch.as_tensor(rng.uniform(2e-3, 0.2, (m, 1)), dtype=F64)
    model.train()
    likelihood.train()
    return model, likelihood, X, tx, ty


def _value_and_grad(model, objective):
    model.zero_grad()
    loss = -objective().sum()
    loss.backward()
    return loss.item(), [p.grad.clone() for p in model.parameters()]


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("prior", [True, False])
def test_value_and_gradient_equal_gpytorch(seed, prior):
    model, likelihood, X, tx, ty = _model(seed, prior=prior)
    assert RBFMarginalLikelihood.applies(model)
    reference = gpytorch.mlls.ExactMarginalLogLikelihood(likelihood, model)
    with gpytorch.settings.max_cholesky_size(10**6):
        want, want_grad = _value_and_grad(model, lambda: reference(model(tx), ty))
    got, got_grad = _value_and_grad(model, RBFMarginalLikelihood(model, _sq_dist(X, X)))
    assert got == pytest.approx(want, rel=1e-11)
    for a, b in zip(got_grad, want_grad):
        assert torch.allclose(a, b, rtol=1e-8, atol=1e-11)
    assert any(float(g.abs().max()) > 1e-3 for g in got_grad)   # a gradient worth comparing


@pytest.mark.parametrize("case", [{"ard": True}, {"kernel": "matern52"}])
def test_other_models_keep_gpytorch(case):
    model = _model(0, **case)[0]
    assert not RBFMarginalLikelihood.applies(model)


def test_a_prior_it_does_not_know_keeps_gpytorch():
    model = _model(0)[0]
    model.covar_module.register_prior(
        "outputscale_prior", gpytorch.priors.GammaPrior(2.0, 1.0), lambda k: k.outputscale,
        lambda k, v: k._set_outputscale(v))
    assert not RBFMarginalLikelihood.applies(model)


def _fit_hyperparameters(demo_windows, targets, **kw):
    gp = GPModelSet(ard=False, train=True, standardise=True, **kw).fit(demo_windows, targets)
    return {k: np.asarray(v) for k, v in gp.hyperparameters().items()}


@pytest.fixture
def windows(demos):
    from p2a import GeoGP

    gp = GeoGP().fit(demos["treble_clef"]).gp
    return gp.X, gp.Yn


def test_training_learns_what_gpytorch_learns(windows, monkeypatch):
    fast = _fit_hyperparameters(*windows)
    monkeypatch.setattr(RBFMarginalLikelihood, "applies", staticmethod(lambda model: False))
    slow = _fit_hyperparameters(*windows)
    for k in slow:
        assert np.allclose(fast[k], slow[k], rtol=1e-6), k
    assert not np.allclose(slow["noise"], 0.01)   # trained away from its start value


def test_a_lost_factor_falls_back_to_gpytorch(windows, monkeypatch):
    want = _fit_hyperparameters(*windows)

    def fail(self):
        raise NotPositiveDefinite("lost")

    monkeypatch.setattr(mll_module.RBFMarginalLikelihood, "__call__", fail)
    got = _fit_hyperparameters(*windows)
    for k in want:
        assert np.allclose(got[k], want[k], rtol=1e-6), k


def test_denormals_are_flushed_only_inside_the_fit(windows):
    tiny = torch.tensor(1e-310, dtype=F64)
    with flush_denormals():
        assert float(tiny * 1.0) == 0.0
    assert float(tiny * 1.0) > 0.0
    _fit_hyperparameters(*windows)
    assert float(tiny * 1.0) > 0.0
    torch.set_flush_denormal(True)      # a caller's own setting is kept
    try:
        with flush_denormals():
            pass
        assert float(tiny * 1.0) == 0.0
    finally:
        torch.set_flush_denormal(False)
