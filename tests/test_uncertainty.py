import numpy as np
import pytest

from p2a import GeoGP, ProcrustesReplay, Similarity
from p2a.uncertainty import TubeCalibration, TubeInputs, coverage, fit_calibration, load_calibration, scores


def _records(rng, n):
    """Straight continuations with errors whose scale grows with the horizon and misfit,
    as the tube's model assumes: the truth is the prediction moved sideways."""
    out = []
    for _ in range(n):
        misfit = float(np.exp(rng.uniform(np.log(0.002), np.log(0.05))))
        H = 40
        x = np.linspace(0.01, 0.4, H)
        pos = np.c_[x, np.zeros(H)]
        inputs = TubeInputs.build(np.c_[np.linspace(-0.2, 0, 20), np.zeros(20)], pos, misfit,
                                  np.zeros(H))
        scale = 0.2 * misfit * inputs.horizon ** 0.8
        truth = pos + np.c_[np.zeros(H), scale * rng.standard_normal(H)]
        out.append({"inputs": inputs, "positions": pos, "truth": truth})
    return out


def _held_out_scores(cal, rng, n=300):
    A, B = [], []
    for r in _records(rng, n):      # held out: fresh draws
        a, b = scores(r["positions"], cal.sigma(r["inputs"]), r["truth"])
        A.append(a)
        B.append(b)
    return np.concatenate(A), np.concatenate(B)


def _binomial_tolerance(level, n_fit, n_test, z=4.0):
    """How far held-out coverage may stray from ``level`` by chance: the conformal quantile
    is itself a sample quantile of ``n_fit`` scores, and the coverage is read on ``n_test``,
    so the binomial variance is level (1 − level)(1/n_fit + 1/n_test); z standard deviations."""
    return z * np.sqrt(level * (1 - level) * (1 / n_fit + 1 / n_test))


@pytest.fixture(scope="module")
def synthetic():
    rng = np.random.default_rng(0)
    cal = fit_calibration(_records(rng, 300), "synthetic")
    return cal, _held_out_scores(cal, rng)


@pytest.mark.parametrize("level", [0.5, 0.8, 0.95])
def test_conformal_tube_covers_held_out_data_at_the_nominal_rate(synthetic, level):
    """Coverage (the mean of its two readings, which the conformal quantile is chosen on) at
        three levels, within a binomial tolerance of the sample sizes. The same check refuses a
    tube 20 % wider or narrower, and a 95 % tube read at 0.93, so it is tight enough to see them."""
    cal, (A, B) = synthetic
    n_fit = cal.info["samples_a"]
    tol = _binomial_tolerance(level, n_fit, len(A))

    def off(q):
        return abs(np.mean(coverage(A, B, q)) - level)

    q = cal.quantile(level)
    assert off(q) <= tol
    wrong = [0.8 * q, 1.2 * q] + ([cal.quantile(level - 0.02)] if level == 0.95 else [])
    for w in wrong:
        assert off(w) > tol
    assert cal.coef[1] > 0.5          # it learned that the error grows with the misfit


def test_tube_is_the_documented_formula_at_the_calibrated_levels(demos):
    """tube(level) = q(level) · P · exp(β · [1, log(misfit + 1e-4), log(spread + 1e-3),
    log(horizon + 1e-2)]), with q read from the calibration's own table at its levels."""
    pred = GeoGP().fit(demos["alpha"]).predict(Similarity(1.3, 0.4, np.zeros(2)).apply(demos["alpha"][:70]))
    cal, inp = pred.calibration, pred.tube_inputs
    x = np.stack([np.ones(len(inp.horizon)), np.full(len(inp.horizon), np.log(inp.misfit + 1e-4)),
                  np.log(inp.spread + 1e-3), np.log(inp.horizon + 1e-2)], axis=1)
    sigma = inp.path_length * np.exp(x @ cal.coef)
    for level in (0.5, 0.8, 0.95):
        (i,) = np.flatnonzero(np.isclose(cal.levels, level))
        assert np.allclose(pred.tube(level), cal.quantiles[i] * sigma, rtol=1e-12, atol=0)
    assert np.allclose(pred.position_std, cal.quantile(0.6827) * sigma, rtol=1e-12, atol=0)


def test_tube_moves_with_the_prompt_and_is_refused_outside_its_range(demos):
    demo = demos["alpha"]
    prompt = demo[:70]
    T = Similarity(2.5, 1.0, np.array([3.0, -1.0]))
    for model in (GeoGP().fit(demo), ProcrustesReplay().fit(demo)):
        a, b = model.predict(prompt), model.predict(T.apply(prompt))
        assert np.allclose(b.tube(0.9), 2.5 * a.tube(0.9), rtol=1e-6)
        assert np.all(a.tube(0.95) > a.tube(0.5)) and np.all(a.tube(0.5) > 0)
    with pytest.raises(ValueError, match="level"):
        a.tube(1.2)
    with pytest.raises(ValueError, match="bundled"):
        load_calibration("no-such-calibration")
    with pytest.raises(ValueError, match="coefficients"):
        TubeCalibration("x", [0.0, 1.0], [0.5], [1.0])


def test_calibration_travels_in_the_checkpoint(demos, tmp_path):
    demo = demos["s"]
    custom = load_calibration("default").to_dict() | {"name": "mine", "coef": [-2.0, 0.1, 0.2, 0.3]}
    model = GeoGP(calibration=custom).fit(demo)
    model.save(tmp_path / "m.pt")
    back = GeoGP.load(tmp_path / "m.pt")
    assert back.calibration.name == "mine"
    prompt = demo[:60]
    assert np.array_equal(back.predict(prompt).tube(0.8), model.predict(prompt).tube(0.8))
    assert not np.allclose(GeoGP().fit(demo).predict(prompt).tube(0.8), model.predict(prompt).tube(0.8))


def test_repeat_calibration_is_narrower_than_the_cross_demo_one_on_a_repeat(demos):
    """The two shipped populations: a tube for prompts from other demonstrations and one for the
    demonstrator's own repeats (what the takeover's operator does)."""
    demo = demos["s"]
    prompt = Similarity(1.7, -2.0, np.array([0.4, 0.1])).apply(demo[:70])
    cross_demo = GeoGP().fit(demo).predict(prompt).tube(0.95)
    repeat = GeoGP(calibration="default_repeat").fit(demo).predict(prompt).tube(0.95)
    assert load_calibration("default_repeat").info["fitted_on"].startswith("repeats")
    assert np.all(repeat > 0) and np.median(repeat) < 0.5 * np.median(cross_demo)
