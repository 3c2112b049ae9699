"""The GP's small linear algebra runs on one BLAS thread, and leaves the process's setting."""

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

from p2a.gp.cached import CachedPredictor
from p2a.gp.threads import SERIAL_BELOW, serial_blas


def _blas_threads() -> list[int]:
    return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]


def test_serial_blas_limits_small_problems_only_and_restores_the_setting():
    with threadpool_limits(2, user_api="blas"):
        assert set(_blas_threads()) == {2}
        with serial_blas(SERIAL_BELOW - 1):
            assert set(_blas_threads()) == {1}
        assert set(_blas_threads()) == {2}
        with serial_blas(SERIAL_BELOW):
            assert set(_blas_threads()) == {2}


def test_a_cached_predictor_factors_and_predicts_on_one_thread(monkeypatch):
    import scipy.linalg

    seen = []
    cholesky, solve = scipy.linalg.cholesky, scipy.linalg.solve_triangular

    def recorded(fn):
        def call(*args, **kwargs):
            seen.append(set(_blas_threads()))
            return fn(*args, **kwargs)
        return call

    monkeypatch.setattr(scipy.linalg, "cholesky", recorded(cholesky))
    monkeypatch.setattr(scipy.linalg, "solve_triangular", recorded(solve))
    X = np.random.default_rng(0).random((40, 3))
    with threadpool_limits(2, user_api="blas"):
        p = CachedPredictor(X, np.sin(X[:, :2]), np.ones((2, 3)), np.ones(2), np.full(2, 0.01),
                            ("rbf", None))
        p.predict(X[:5])
        assert set(_blas_threads()) == {2}
    assert len(seen) >= 3 and all(s == {1} for s in seen)
