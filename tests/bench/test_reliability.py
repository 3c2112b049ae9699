import numpy as np
import pytest

from p2a.bench.reliability import ece, plot_reliability, reliability


def test_a_calibrated_source_has_small_ece_and_an_overconfident_one_does_not():
    rng = np.random.default_rng(0)
    conf = rng.uniform(0, 1, 20000)
    right = rng.uniform(0, 1, 20000) < conf          # right as often as it says
    assert ece(conf, right) < 0.02
    assert ece(np.minimum(conf + 0.3, 1.0), right) > 0.2
    bins = reliability(conf, right)
    assert len(bins) == 10 and abs(sum(b["share"] for b in bins) - 1) < 1e-12


def test_reliability_checks_its_input_and_plots(tmp_path):
    with pytest.raises(ValueError, match="equal-length"):
        reliability([0.5, 0.6], [True])
    plot_reliability({"a": ([0.2, 0.9], [False, True])}, tmp_path / "r.png")
    assert (tmp_path / "r.png").stat().st_size > 1000
