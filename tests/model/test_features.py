import numpy as np
import pytest

from p2a.geometry.paths import start_frame
from p2a.geometry.similarity import rotation
from p2a.model.features import FeatureFrame, FeatureLayout, dataset, step_features, windows


def test_encode_decode_roundtrip():
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(50, 2))
    f = FeatureFrame(np.array([0.3, -0.1]), rotation(0.7), 2.0)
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


@pytest.mark.parametrize("xi", [[-0.1, 1.0, 1.0], [0.4, 0.9, 0.2, 0.7]])
def test_renormalised_puts_the_direction_on_the_sphere(xi):
    out = FeatureLayout.renormalised(np.array(xi))
    u = 2 * out[1:] - 1
    assert out[0] == max(xi[0], 0.0) and np.linalg.norm(u) == pytest.approx(1.0)
    v = 2 * np.array(xi[1:]) - 1
    assert np.allclose(u, v / np.linalg.norm(v))


def test_encode_decode_roundtrip_in_3d():
    rng = np.random.default_rng(2)
    pts = np.cumsum(rng.normal(size=(40, 3)), axis=0)
    f = FeatureFrame(pts[0], start_frame(pts), 5.0)
    xi = f.encode(pts)
    assert xi.shape == (40, 4) and xi.min() >= 0 and xi[:, 1:].max() <= 1
    assert np.allclose(np.linalg.norm(2 * xi[1:, 1:] - 1, axis=1), 1.0)
    assert np.allclose(xi[0], [0.0, 1.0, 0.5, 0.5])    # the origin reads as the first axis
    assert np.allclose(f.decode(xi), pts, atol=1e-12)


def test_3d_features_turn_with_the_trajectory():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(3)
    pts = np.cumsum(rng.normal(size=(30, 3)), axis=0)
    R = Rotation.random(random_state=4).as_matrix()
    moved = 2.5 * pts @ R.T + np.array([1.0, -2.0, 0.5])
    def xi(p):
        r = np.linalg.norm(p - p[0], axis=1).max()
        return FeatureFrame(p[0], start_frame(p), r).encode(p)
    assert np.allclose(xi(moved), xi(pts), atol=1e-12)


def test_layout_counts_columns_once():
    lay = FeatureLayout(3, "xi+dxi")
    xi = np.random.default_rng(0).random((12, lay.n_xi))
    X, Y = dataset(xi, 5, lay.kind)
    assert X.shape == (7, lay.inputs(5)) and Y.shape == (7, lay.n_xi)
    out = np.empty(lay.n_zeta)
    lay.zeta_one(xi[3], xi[2], out)
    assert np.allclose(out, lay.zeta(xi)[3])
    with pytest.raises(ValueError, match="2-D and 3-D"):
        FeatureLayout(4)
