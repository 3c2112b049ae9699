import gpytorch
import numpy as np
import pytest
import scipy.linalg

from p2a.gp.cached import CachedPredictor
from p2a.gp.kernels import make_kernel
from p2a.gp.model_set import GPModelSet
from p2a.gp.training import TrainSettings


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(0)
    X = rng.random((80, 6))
    Y = np.c_[np.sin(3 * X.sum(1)), X[:, 0] ** 2, 0.01 * X[:, 1]]
    Xs = rng.random((9, 6))
    return X, Y, Xs


def closed_form(X, Y, Xs, ls, sf2, sn2):
    def k(A, B):
        d2 = ((A[:, None, :] - B[None, :, :]) / ls) ** 2
        return sf2 * np.exp(-0.5 * d2.sum(-1))
    L = np.linalg.cholesky(k(X, X) + sn2 * np.eye(len(X)))
    alpha = scipy.linalg.cho_solve((L, True), Y)
    ks = k(Xs, X)
    v = scipy.linalg.solve_triangular(L, ks.T, lower=True)
    return ks @ alpha, sf2 - (v * v).sum(0)


def test_posterior_equals_closed_form_cholesky(data):
    X, Y, Xs = data
    gp = GPModelSet(lengthscale=0.7, outputscale=1.3, noise=0.02).fit(X, Y)
    mean, var = gp.predict(Xs)
    m_ref, v_ref = closed_form(X, Y, Xs, 0.7, 1.3, 0.02)
    assert np.abs(mean - m_ref).max() < 1e-9
    assert np.abs(var - v_ref[:, None]).max() < 1e-9
    gm, gv = gp.predict_gpytorch(Xs)
    assert np.abs(gm - m_ref).max() < 1e-9 and np.abs(gv - v_ref[:, None]).max() < 1e-9


@pytest.mark.parametrize("kernel", ["rbf", "matern52", "matern32", "matern12",
                                    {"_target_": "gpytorch.kernels.RQKernel"}])
@pytest.mark.parametrize("standardise", [False, True])
def test_cached_predictor_equals_gpytorch(data, kernel, standardise):
    X, Y, Xs = data
    gp = GPModelSet(kernel=kernel, standardise=standardise).fit(X, Y)
    mean, var = gp.predict(Xs)
    gm, gv = gp.predict_gpytorch(Xs)
    assert np.abs(mean - gm).max() < 1e-9
    assert np.abs(var - gv).max() < 1e-9


def test_tied_hyperparameters_share_one_factor(data):
    X, Y, _ = data
    assert GPModelSet().fit(X, Y).predictor.tied
    trained = GPModelSet(train={"iterations": 15}).fit(X, Y)
    assert not trained.predictor.tied and len(trained.predictor.groups) == 3


@pytest.mark.parametrize("optimizer", ["adam", "lbfgs"])
def test_training_raises_marginal_likelihood_and_keeps_noise_floor(data, optimizer):
    X, Y, Xs = data
    fixed = GPModelSet(standardise=True).fit(X, Y)
    trained = GPModelSet(standardise=True, train={"optimizer": optimizer, "iterations": 30,
                                                  "lr": 0.1 if optimizer == "adam" else 0.5,
                                                  "noise_floor": 1e-3}).fit(X, Y)
    assert trained.log_marginal_likelihood() > fixed.log_marginal_likelihood() + 1.0
    assert trained.hyperparameters()["noise"].min() >= 1e-3
    gm, gv = trained.predict_gpytorch(Xs)
    mean, var = trained.predict(Xs)
    assert np.abs(mean - gm).max() < 1e-9 and np.abs(var - gv).max() < 1e-9


def test_restoring_hyperparameters_reproduces_predictions(data):
    X, Y, Xs = data
    trained = GPModelSet(train={"iterations": 10}).fit(X, Y)
    again = GPModelSet(train={"iterations": 10}).fit(X, Y, raw_state=trained.raw_state())
    assert np.array_equal(trained.predict(Xs)[0], again.predict(Xs)[0])


def test_bad_settings_and_inputs(data):
    X, Y, _ = data
    for kw, msg in [({"lengthscale": 0}, "lengthscale"), ({"noise": -1}, "noise"),
                    ({"outputscale": float("inf")}, "outputscale"),
                    ({"train": {"optimizer": "sgd"}}, "optimizer"),
                    ({"train": {"iterations": 0}}, "iterations"),
                    ({"train": "yes"}, "train")]:
        with pytest.raises(ValueError, match=msg):
            GPModelSet(**kw)
    with pytest.raises(ValueError, match="unknown kernel"):
        GPModelSet(kernel="cubic").fit(X, Y)
    with pytest.raises(ValueError, match="NaN"):
        GPModelSet().fit(np.where(X > 0.99, np.nan, X), Y)
    with pytest.raises(ValueError, match="not fitted"):
        GPModelSet().predict(X)
    assert TrainSettings.parse({"enabled": False}) is None


def test_make_kernel_passes_ard_dims():
    import torch
    k = make_kernel("matern52", 4, torch.Size([3]))
    assert isinstance(k, gpytorch.kernels.MaternKernel) and k.lengthscale.shape == (3, 1, 4)


def test_cached_predictor_doc_shapes():
    X = np.random.default_rng(0).random((10, 2))
    p = CachedPredictor(X, X, np.ones((2, 2)), np.ones(2), np.full(2, 0.1), ("rbf", None))
    mean, var = p.predict(X)
    assert mean.shape == (10, 2) and np.all(var > 0)


@pytest.mark.parametrize("kernel", ["rbf", "matern12", {"_target_": "gpytorch.kernels.RQKernel"}])
@pytest.mark.parametrize("train", [False, {"iterations": 10}])
def test_single_input_fast_path_equals_gpytorch(data, kernel, train):
    X, Y, Xs = data
    gp = GPModelSet(kernel=kernel, train=train, standardise=True).fit(X, Y)
    gm, gv = gp.predict_gpytorch(Xs)
    for i, x in enumerate(Xs):
        mean, var = gp.predictor.predict_one(x)
        assert np.abs(mean * gp.y_scale + gp.y_mean - gm[i]).max() < 1e-9
        assert np.abs(var * gp.y_scale ** 2 - gv[i]).max() < 1e-9


@pytest.mark.parametrize("kernel, ard, train", [
    ("rbf", False, False),                  # isotropic, tied: the expanded-distance step
    ("rbf", False, {"iterations": 10}),     # isotropic, one group per output
    ("rbf", True, {"iterations": 10}),      # ARD: explicit differences
    ("matern12", False, False),             # Matérn: explicit differences
])
def test_rollout_step_equals_gpytorch_and_finds_the_nearest_input(data, kernel, ard, train):
    X, Y, Xs = data
    gp = GPModelSet(kernel=kernel, ard=ard, train=train, standardise=True).fit(X, Y)
    p = gp.predictor
    assert p._iso == (kernel == "rbf" and not ard)
    gm, _ = gp.predict_gpytorch(Xs)
    near = np.vstack([Xs, X[[3, 41]] + 1e-9])          # two inputs all but on training ones
    for i, x in enumerate(near):
        mean, nearest = p.mean_one_nearest(x)
        if i < len(Xs):
            assert np.abs(mean * gp.y_scale + gp.y_mean - gm[i]).max() < 1e-9
        ls = p.lengthscale[p.groups[0][1]]
        assert nearest == int(np.argmin((((X - x) / ls) ** 2).sum(1)))
    assert p.mean_one_nearest(near[-2])[1] == 3 and p.mean_one_nearest(near[-1])[1] == 41


@pytest.mark.parametrize("kernel, ard, train", [
    ("rbf", False, False), ("rbf", False, {"iterations": 10}), ("rbf", True, {"iterations": 10}),
    ("matern12", False, False),
])
def test_doubt_is_the_one_point_variance_ratio_and_bounds_the_full_one(data, kernel, ard, train):
    """mean_doubt_nearest: the same mean and nearest input as the rollout step; per output
    the latent ÷ prior variance given the nearest training input alone, which is at least
    the full GP's ratio — σn² ÷ (σf² + σn²) on a training input, 1 far from all of them."""
    X, Y, Xs = data
    gp = GPModelSet(kernel=kernel, ard=ard, train=train, standardise=True).fit(X, Y)
    p = gp.predictor
    _, var = p.predict(Xs)
    for i, x in enumerate(Xs):
        mean, doubt, nearest = p.mean_doubt_nearest(x)
        m1, n1 = p.mean_one_nearest(x)
        assert np.allclose(mean, m1, atol=1e-12) and nearest == n1
        for j in range(Y.shape[1]):
            k = p._kernel(x[None, :], X, j)[0].max()        # the nearest under output j's kernel
            sf2, sn2 = p.outputscale[j], p.noise[j]
            assert np.isclose(doubt[j], 1 - k * k / (sf2 * (sf2 + sn2)), atol=1e-9)
        assert np.all(doubt >= var[i] / p.outputscale - 1e-9)
    at = p.mean_doubt_nearest(X[5])[1]              # on a training input: σn² ÷ (σf² + σn²)
    assert np.allclose(at, p.noise / (p.outputscale + p.noise), atol=1e-9)
    far = p.mean_doubt_nearest(X[5] + 1e3)
    assert np.allclose(far[1], 1.0) and np.allclose(far[0], 0.0, atol=1e-12)


def test_the_cached_predictor_names_non_finite_input(data):
    X, Y, _ = data
    bad = X.copy()
    bad[3, 2] = np.nan
    args = (np.ones((3, 6)), np.ones(3), np.full(3, 0.01), ("rbf", None))
    with pytest.raises(ValueError, match="NaN or inf"):
        CachedPredictor(bad, Y, *args)
    with pytest.raises(ValueError, match="NaN or inf"):
        CachedPredictor(X, Y, np.full((3, 6), np.inf), *args[1:])


def test_repeated_inputs_fit_with_the_lengthscale_prior():
    """A pen that pauses repeats its windows; scipy's cKDTree crashed the process on them while
    denormals were flushed (an Omniglot drawing, its pen-up moves joined)."""
    from p2a import GeoGP
    from p2a.datasets.omniglot import load_omniglot

    path = load_omniglot().drawings(alphabet="Greek", character="character18", drawer=7)[0].joined(20.0)
    assert np.sum(np.all(np.diff(path, axis=0) == 0, axis=1)) >= 10
    assert GeoGP().fit(path).fitted
