import numpy as np
import pytest

from p2a import CartesianGP, ProcrustesReplay, Similarity


def test_cartesian_gp_reproduces_an_unmoved_prefix(demos):
    """In the demo's own frame the metre-scaled Cartesian GP (ℓ = 0.1 m) does fine — it is the
    transforms that break it. The default is the paper's ℓ = 1 (the benchmark's peer)."""
    assert CartesianGP().gp_settings["lengthscale"] == 1.0
    demo = demos["alpha"]
    k = 80
    pred = CartesianGP(lengthscale=0.1).fit(demo).predict(demo[:k], max_steps=len(demo) - k,
                                                          stop=False)
    err = np.linalg.norm(pred.positions - demo[k:], axis=1).mean()
    assert pred.positions.shape == (len(demo) - k, 2) and pred.std.shape == (len(demo) - k, 2)
    assert err < 0.01


def test_cartesian_gp_stops_near_demo_end(demos):
    demo = demos["s"]
    pred = CartesianGP().fit(demo).predict(demo[:100])
    assert pred.stop_reason == "converged"
    assert np.hypot(*(pred.positions[-1] - demo[-1])) <= 0.05 * np.ptp(demo, axis=0).max()


def test_procrustes_replay_is_exact_on_a_moved_prefix(demos):
    demo = demos["heart"]
    T = Similarity(0.4, 2.5, np.array([3.0, 1.0]))
    pred = ProcrustesReplay().fit(demo).predict(T.apply(demo[:100]))
    assert pred.steps == len(demo) - 100 and pred.stop_reason == "converged"
    assert np.allclose(pred.positions, T.apply(demo[100:]), atol=1e-9)
    short = ProcrustesReplay().fit(demo).predict(T.apply(demo[:100]), max_steps=10)
    assert short.steps == 10 and short.stop_reason == "max_steps"


@pytest.mark.parametrize("cls", [CartesianGP, ProcrustesReplay])
def test_baseline_bad_input(cls, demos):
    with pytest.raises(ValueError, match="not fitted"):
        cls().predict(demos["s"][:50])
    model = cls().fit(demos["s"])
    with pytest.raises(ValueError, match="does not move"):
        model.predict(np.ones((30, 2)))
    with pytest.raises(ValueError, match="shape"):
        model.predict(np.ones((30, 3)))
    with pytest.raises(ValueError, match="NaN"):
        model.predict(np.full((30, 2), np.nan))
    with pytest.raises(ValueError):
        cls().fit(np.ones((40, 2)))
