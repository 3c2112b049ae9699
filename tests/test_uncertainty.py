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


def test_conformal_tube_covers_held_out_data_at_the_nominal_rate():
    rng = np.random.default_rng(0)
    cal = fit_calibration(_records(rng, 300), "synthetic")
    A, B = [], []
    for r in _records(rng, 300):      # held out: fresh draws
        a, b = scores(r["positions"], cal.sigma(r["inputs"]), r["truth"])
        A.append(a)
        B.append(b)
    A, B = np.concatenate(A), np.concatenate(B)
    for level in (0.5, 0.8, 0.95):
        got = np.mean(coverage(A, B, cal.quantile(level)))
        assert got == pytest.approx(level, abs=0.03)
    assert cal.coef[0, 1] > 0.5       # it learned that the error grows with the misfit


def _two_populations(rng, n):
    """Repeats (misfit < 1e-3, errors ~1e-4 of the path) and other people (misfit 3e-3 to
    3e-2, errors ~3e-2 whatever the misfit): one log-linear model cannot fit both."""
    out = []
    for i in range(n):
        repeat = i % 2 == 0
        misfit = float(np.exp(rng.uniform(np.log(1e-5), np.log(8e-4)) if repeat
                              else rng.uniform(np.log(3e-3), np.log(3e-2))))
        H = 30
        pos = np.c_[np.linspace(0.01, 0.3, H), np.zeros(H)]
        inputs = TubeInputs.build(np.c_[np.linspace(-0.2, 0, 20), np.zeros(20)], pos, misfit,
                                  np.zeros(H))
        level = 2e-5 if repeat else 6e-3
        truth = pos + np.c_[np.zeros(H), level * inputs.horizon * rng.standard_normal(H)]
        out.append({"inputs": inputs, "positions": pos, "truth": truth, "repeat": repeat})
    return out


def test_misfit_regimes_each_cover_their_own_population():
    rng = np.random.default_rng(1)
    cal = fit_calibration(_two_populations(rng, 400), "regimes", misfit_edges=[1e-3])
    assert cal.coef.shape == (2, 4) and cal.quantiles.shape[0] == 2
    held_out = _two_populations(rng, 400)
    widths = {True: [], False: []}
    for repeat in (True, False):
        A, B = [], []
        for r in (r for r in held_out if r["repeat"] == repeat):
            assert cal.regime(r["inputs"]) == (0 if repeat else 1)
            a, b = scores(r["positions"], cal.sigma(r["inputs"]), r["truth"])
            A.append(a)
            B.append(b)
            widths[repeat].append(np.median(cal.half_width(r["inputs"], 0.95)))
        A, B = np.concatenate(A), np.concatenate(B)
        for level in (0.5, 0.8, 0.95):
            q = cal.quantile(level, 0 if repeat else 1)
            assert np.mean(coverage(A, B, q)) == pytest.approx(level, abs=0.04)
    assert np.median(widths[True]) < 0.05 * np.median(widths[False])
    back = TubeCalibration.from_dict(cal.to_dict())
    r = held_out[0]
    assert np.array_equal(back.half_width(r["inputs"]), cal.half_width(r["inputs"]))
    with pytest.raises(ValueError, match="ascending"):
        TubeCalibration("x", [[0.0] * 4] * 3, [0.5], [[1.0]] * 3, misfit_edges=[0.01, 0.001])
    with pytest.raises(ValueError, match="regime 0"):
        fit_calibration(held_out, "empty-low", misfit_edges=[1e-9])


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
    shipped = load_calibration("default")
    custom = shipped.to_dict() | {"name": "mine", "coef": [[-2.0, 0.1, 0.2, 0.3]] * len(shipped.coef)}
    model = GeoGP(calibration=custom).fit(demo)
    model.save(tmp_path / "m.pt")
    back = GeoGP.load(tmp_path / "m.pt")
    assert back.calibration.name == "mine"
    prompt = demo[:60]
    assert np.array_equal(back.predict(prompt).tube(0.8), model.predict(prompt).tube(0.8))
    assert not np.allclose(GeoGP().fit(demo).predict(prompt).tube(0.8), model.predict(prompt).tube(0.8))
