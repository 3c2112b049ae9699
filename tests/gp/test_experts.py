import numpy as np
import pytest

from p2a import GeoGP, Similarity
from p2a.bench.long_demo import long_demo
from p2a.gp.cached import CachedPredictor
from p2a.gp.experts import LocalExperts, expert_ranges
from p2a.metrics import shape_error


def test_ranges_cover_everything_with_the_asked_overlap():
    for n, size, overlap in [(1000, 400, 100), (401, 400, 100), (399, 400, 100), (2500, 300, 50)]:
        r = expert_ranges(n, size, overlap)
        covered = np.zeros(n, bool)
        for s, e in r:
            assert e - s == min(size, n)
            covered[s:e] = True
        assert covered.all() and r[0][0] == 0 and r[-1][1] == n
        for (_, e0), (s1, _) in zip(r, r[1:]):
            assert e0 - s1 >= overlap


def _walk(n=1200, d=4, seed=0):
    rng = np.random.default_rng(seed)
    X = np.cumsum(rng.normal(scale=0.1, size=(n, d)), axis=0)
    X[:, 0] += 0.05 * np.arange(n)               # it moves on, as a demonstration does
    Y = np.c_[np.sin(X[:, 0]), np.cos(X[:, 1]) * X[:, 2]]
    return X, Y


def test_experts_agree_with_one_exact_gp_inside_their_runs():
    X, Y = _walk()
    hp = (np.full((2, X.shape[1]), 0.5), np.ones(2), np.full(2, 1e-4), ("rbf", None))
    exact = CachedPredictor(X, Y, *hp)
    local = LocalExperts(X, Y, *hp, size=300, overlap=80)
    probe = X[::7] + 0.01
    m_exact, v_exact = exact.predict(probe)
    m_local, v_local = local.predict(probe)
    diff = np.abs(m_local - m_exact)
    assert diff.max() < 1e-3     # each probe is >= overlap/2 windows from its run's edge
    assert np.all(v_local >= v_exact - 1e-9)     # less data can only be less sure
    mean, var, i = local.predict_one_nearest(probe[10])
    assert np.allclose(mean, m_local[10]) and np.allclose(var, v_local[10])
    assert abs(i - 70) <= 3


def test_a_rollout_moves_through_neighbouring_experts_only():
    X, Y = _walk()
    hp = (np.full((2, X.shape[1]), 0.5), np.ones(2), np.full(2, 1e-4), ("rbf", None))
    local = LocalExperts(X, Y, *hp, size=300, overlap=80)
    st = local.stepper()
    for x in X[100:1100:3]:                        # walk along the data, as a rollout does
        _, index = st.mean_one_nearest(x)
    assert np.all(np.abs(np.diff(st.used)) <= 1)
    again = local.stepper()                        # with the doubt: the same walk
    for j, x in enumerate(X[100:1100:3]):
        mean, doubt, index = again.mean_doubt_nearest(x)
        assert again.used[-1] == st.used[j] and doubt.max() < 0.05
    assert again.used == st.used
    assert st.used[0] == 0 and st.used[-1] == len(local.experts) - 1
    inputs = X[100:1100:3]
    assert np.allclose(st.variance(inputs), local.predict_with(inputs, st.used)[1])
    with pytest.raises(ValueError, match="overlap"):
        LocalExperts(X, Y, *hp, size=100, overlap=60)


def test_geogp_switches_to_experts_on_a_long_demo_and_still_gives_it_back(tmp_path):
    demo = long_demo(3000)
    model = GeoGP().fit(demo)
    assert isinstance(model.gp.predictor, LocalExperts)
    assert isinstance(GeoGP().fit(demo[:600]).gp.predictor, CachedPredictor)
    T = Similarity(0.7, 2.0, np.array([-0.3, 0.4]))
    k = 1500
    pred = model.predict(T.apply(demo[:k]))
    assert pred.stop_reason == "converged"
    assert shape_error(T.apply(demo[k:]), pred.positions) < 0.01
    assert np.all(np.isfinite(pred.tube(0.95))) and np.all(pred.std >= 0)
    model.save(tmp_path / "long.pt")
    back = GeoGP.load(tmp_path / "long.pt")
    assert np.array_equal(back.predict(T.apply(demo[:k])).positions, pred.positions)
    with pytest.raises(ValueError, match="local_experts"):
        GeoGP(local_experts={"above": 10, "size": 40, "overlap": 30})
    with pytest.raises(ValueError, match="local_experts"):
        GeoGP(local_experts={"above": 10, "sise": 40})
