import numpy as np
import pytest

from p2a.metrics import endpoint_error, path_error, path_length, shape_error


def test_path_error_is_the_paper_sum():
    a = np.c_[np.arange(5.0), np.zeros(5)]
    assert path_error(a, a + [0, 2]) == pytest.approx(10.0)
    assert path_error(a, a[:3] + [0, 1]) == pytest.approx(3.0)


def test_shape_error_ignores_timing_and_scales():
    t = np.linspace(0, 1, 50)
    a = np.c_[t, t ** 2]
    b = np.c_[t ** 3, t ** 6]  # same curve, different timing
    assert shape_error(a, b) < 1e-3
    assert shape_error(3 * a, 3 * a + [0, 0.3]) == pytest.approx(0.3 / path_length(3 * a), rel=1e-9)


def test_endpoint_and_errors():
    assert endpoint_error([[0, 0], [3, 4]], [[0, 0], [0, 0]]) == pytest.approx(5.0)
    with pytest.raises(ValueError, match="does not move"):
        shape_error(np.ones((4, 2)), np.ones((4, 2)))
