"""The rollout's positional spread (the variance behind the tube's ``spread`` input) against
an independent computation: the decoding's Jacobian, taken by finite differences of the
feature map's inverse written out here, applied to the features' covariance."""

import numpy as np
import pytest

from p2a.geometry.similarity import rotation
from p2a.model.rollout import position_variance


def _decode(xi, origin, R, scale):
    """ξ̃ = [r̃, (u + 1)/2] -> origin + scale · r̃ · R u/|u| (the inverse of the feature map)."""
    u = 2.0 * xi[1:] - 1.0
    return origin + scale * xi[0] * (R @ (u / np.linalg.norm(u)))


def _linearised_variance(xi, std, origin, R, scale, h=1e-6):
    """trace(J diag(std²) Jᵀ), J the decoding's Jacobian at ξ̃ by central differences."""
    J = np.empty((len(origin), len(xi)))
    for k in range(len(xi)):
        e = np.zeros(len(xi))
        e[k] = h
        J[:, k] = (_decode(xi + e, origin, R, scale) - _decode(xi - e, origin, R, scale)) / (2 * h)
    return float(np.trace(J @ np.diag(std ** 2) @ J.T))


def _random_rotation(rng, d):
    if d == 2:
        return rotation(rng.uniform(-np.pi, np.pi))
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    return q * np.sign(np.diag(r))


@pytest.mark.parametrize("d", [2, 3])
def test_position_variance_is_the_decodings_linearisation(d):
    """Each sample: its radius's variance along the radius, and the direction's — the same
    std on each direction feature, so the tangent plane's share is exact — across it."""
    rng = np.random.default_rng(d)
    n = 50
    dirs = rng.standard_normal((n, d))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    radii = rng.uniform(0.2, 1.3, n)
    xi = np.column_stack([radii, (dirs + 1.0) / 2.0])
    std = np.column_stack([rng.uniform(1e-4, 3e-2, n),
                           np.repeat(rng.uniform(1e-4, 3e-2, (n, 1)), d, axis=1)])
    scale, origin, R = 0.37, rng.standard_normal(d), _random_rotation(rng, d)
    got = position_variance(std, radii, scale)
    want = [_linearised_variance(x, s, origin, R, scale) for x, s in zip(xi, std)]
    assert got.shape == (n,)
    np.testing.assert_allclose(got, want, rtol=1e-6)
    # the direction's part is what sets the tube's spread: it is not negligible here
    radial = scale ** 2 * std[:, 0] ** 2
    assert np.median((got - radial) / got) > 0.3


def test_a_sample_at_the_origin_has_only_the_radial_spread():
    std = np.array([[0.02, 0.5, 0.5]])
    assert position_variance(std, np.array([0.0]), 3.0)[0] == pytest.approx((3.0 * 0.02) ** 2)
