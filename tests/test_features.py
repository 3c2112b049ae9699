import numpy as np
import pytest

from p2a.features import FeatureFrame, dataset, project_to_circle, step_features, windows


def test_encode_decode_roundtrip():
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(50, 2))
    f = FeatureFrame(np.array([0.3, -0.1]), 0.7, 2.0)
    xi = f.encode(pts)
    assert xi.shape == (50, 3) and xi.min() >= 0 and xi[:, 1:].max() <= 1
    assert np.allclose(f.decode(xi), pts, atol=1e-12)


def test_windows_and_dataset_targets():
    xi = np.arange(36, dtype=float).reshape(12, 3)
    X, Y = dataset(xi, 4, "xi")
    assert X.shape == (8, 12) and Y.shape == (8, 3)
    assert np.allclose(X[0], xi[0:4].ravel())          # window for step 4 = ξ0..ξ3
    assert np.allclose(Y[0], xi[4] - xi[3])            # target = per-step increment
    assert windows(step_features(xi, "xi"), 4).shape == (9, 12)


def test_xi_dxi_features_have_six_per_step():
    xi = np.cumsum(np.ones((12, 3)), axis=0)
    z = step_features(xi, "xi+dxi")
    assert z.shape == (12, 6) and np.allclose(z[0, 3:], 0) and np.allclose(z[1:, 3:], 1)
    X, _ = dataset(xi, 10, "xi+dxi")
    assert X.shape == (2, 60)


def test_unknown_features_and_short_input():
    with pytest.raises(ValueError, match="unknown features"):
        step_features(np.zeros((3, 3)), "polar")
    with pytest.raises(ValueError, match="at least window"):
        windows(np.zeros((3, 3)), 5)


def test_project_to_circle():
    xi = np.array([[-0.1, 1.0, 1.0]])
    out = project_to_circle(xi)
    c, s = 2 * out[0, 1] - 1, 2 * out[0, 2] - 1
    assert out[0, 0] == 0 and np.hypot(c, s) == pytest.approx(1.0)
