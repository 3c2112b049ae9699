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
    assert cal.coef[1] > 0.5          # it learned that the error grows with the misfit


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


def test_repeat_calibration_is_narrower_than_the_cross_person_one_on_a_repeat(demos):
    """The two shipped populations: a tube for other people's prompts and one for the
    demonstrator's own repeats (what the takeover's operator does)."""
    demo = demos["s"]
    prompt = Similarity(1.7, -2.0, np.array([0.4, 0.1])).apply(demo[:70])
    strangers = GeoGP().fit(demo).predict(prompt).tube(0.95)
    repeat = GeoGP(calibration="default_repeat").fit(demo).predict(prompt).tube(0.95)
    assert load_calibration("default_repeat").info["fitted_on"].startswith("repeats")
    assert np.all(repeat > 0) and np.median(repeat) < 0.5 * np.median(strangers)
