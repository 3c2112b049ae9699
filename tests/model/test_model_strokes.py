"""GeoGP on drawings of several strokes: exact copies, equivariance, one-stroke identity,
renditions, checkpoints, and what it says about prompts that do not fit."""

from __future__ import annotations

import numpy as np
import pytest

from p2a import Drawing, GeoGP, Similarity
from p2a.datasets.demos import load_demo
from p2a.metrics import shape_error


def _drawing() -> Drawing:
    s, a = load_demo("s"), load_demo("alpha")
    second = 0.5 * (a - a[0]) + s[-1] + [0.05, 0.0]
    dot = second[-1] + np.array([[0.03, 0.0], [0.031, 0.001], [0.032, 0.0]])
    return Drawing([s, second, dot], gaps=[0.3, 0.2])


DRAWING = _drawing()
MOVE = Similarity(1.7, 0.8, [0.4, -0.2])


@pytest.fixture(scope="module")
def model():
    return GeoGP().fit(DRAWING)


def _truth(whole: Drawing, prompt: Drawing) -> list[np.ndarray]:
    n = prompt.n_strokes
    head = np.zeros((0, whole.dim)) if prompt.lifted else whole.strokes[n - 1][len(prompt.strokes[-1]):]
    return [head, *whole.strokes[n:]]


CUTS = [0.3, 0.5, 0.7, float(DRAWING.stroke_lengths[0] / DRAWING.arc_length),
        float(DRAWING.stroke_lengths[:2].sum() / DRAWING.arc_length)]


@pytest.mark.parametrize("fraction", CUTS)
def test_exact_copies_are_completed_stroke_by_stroke(model, fraction):
    whole = DRAWING.moved(MOVE)
    prompt = whole.cut(fraction)
    pred = model.predict(prompt)
    truth = _truth(whole, prompt)
    assert len(pred.strokes) == len(truth)
    assert np.array_equal(pred.positions, np.concatenate(pred.strokes))
    for got, want in zip(pred.strokes, truth):
        assert (len(got) == 0) == (len(want) == 0)
        if len(want) > 1:       # shape error: relative to the true stroke's length
            assert shape_error(want, got) < 5e-3
    assert pred.fits and pred.info["residual"] < 1e-9
    assert pred.tube(0.95).shape == (pred.steps,)
    assert pred.info["pen_up"] == list(DRAWING.gaps[-(len(truth) - 1):]) if len(truth) > 1 else True


def test_a_prompt_at_a_lift_starts_with_an_empty_stroke(model):
    prompt = DRAWING.moved(MOVE).cut(CUTS[3])
    assert prompt.lifted and prompt.n_strokes == 1
    pred = model.predict(prompt)
    assert len(pred.strokes[0]) == 0 and [len(s) for s in pred.strokes[1:]] == [
        len(s) for s in DRAWING.strokes[1:]]
    assert np.allclose(pred.strokes[1], MOVE.apply(DRAWING.strokes[1]), atol=1e-9)


def test_prediction_of_a_drawing_is_equivariant(model):
    prompt = DRAWING.cut(0.6)
    T = Similarity(0.4, -2.1, [3.0, 1.0])
    a, b = model.predict(prompt), model.predict(prompt.moved(T))
    assert a.stroke_sizes == b.stroke_sizes
    assert np.allclose(T.apply(a.positions), b.positions, atol=1e-6 * T.scale)


def test_a_one_stroke_drawing_is_the_array_bit_for_bit():
    demo = load_demo("heart")
    prompt = Similarity(1.3, 0.4, [0.1, 0.2]).apply(demo[:70])
    plain = GeoGP().fit(demo).predict(prompt)
    drawn = GeoGP().fit(Drawing([demo])).predict(Drawing([prompt]))
    assert np.array_equal(plain.positions, drawn.positions) and np.array_equal(plain.std, drawn.std)
    assert drawn.stroke_sizes is None and len(drawn.strokes) == 1


def test_inside_the_first_stroke_it_predicts_as_that_stroke_alone(model):
    prompt = DRAWING.moved(MOVE).cut(0.2)
    alone = GeoGP().fit(DRAWING.strokes[0]).predict(prompt.strokes[0])
    pred = model.predict(prompt)
    assert np.array_equal(pred.strokes[0], alone.positions)


def test_a_finished_stroke_drawn_backwards_is_matched_reversed(model):
    whole = DRAWING.moved(MOVE)
    second = whole.strokes[1]
    prompt = Drawing([whole.strokes[0][::-1], second[:len(second) // 2]], gaps=[0.3])
    pred = model.predict(prompt)
    assert pred.info["reversed"] == [True] and pred.info["residual"] < 1e-9
    assert len(pred.strokes) == 2


def test_a_prompt_with_more_strokes_than_the_skill_does_not_fit():
    demo = load_demo("s")
    one = GeoGP().fit(demo)
    prompt = Drawing([demo, demo[:30] + 0.1], gaps=[0.2])
    pred = one.predict(prompt)
    assert not pred.fits and "more stroke" in pred.info["misfit_note"] and pred.steps == 0


def test_the_pen_up_time_follows_the_prompts_pace(model):
    whole = DRAWING.moved(MOVE)
    slow = [np.stack([np.interp(np.linspace(0, len(s) - 1, 2 * len(s) - 1), np.arange(len(s)), s[:, j])
                      for j in range(2)], axis=1) for s in whole.strokes]
    prompt = Drawing([slow[0], slow[1][:40]], gaps=[0.6])
    pred = model.predict(prompt)
    assert pred.info["pace"] == pytest.approx(2.0, rel=0.05)
    assert pred.info["pen_up"] == [pytest.approx(0.4, rel=0.05)]
    assert len(pred.strokes[-1]) == pytest.approx(2 * len(DRAWING.strokes[-1]) - 1, abs=1)


@pytest.mark.parametrize("fraction, cap", [(0.5, 50), (0.5, 200), (0.7, 16)])
def test_max_steps_caps_the_whole_drawing_and_begins_it(model, fraction, cap):
    prompt = DRAWING.moved(MOVE).cut(fraction)
    pred, full = model.predict(prompt, max_steps=cap), model.predict(prompt)
    assert pred.steps == cap and pred.stop_reason == "max_steps" and sum(pred.stroke_sizes) == cap
    assert np.allclose(pred.positions, full.positions[:cap], atol=1e-9)


def test_renditions_of_drawings_are_combined_stroke_by_stroke():
    other = Drawing([s * 1.05 + 0.01 * np.sin(np.arange(len(s)))[:, None] for s in DRAWING.strokes],
                    DRAWING.gaps)
    both = GeoGP().fit([DRAWING, other])
    assert len(both.renditions) == 2 and both.renditions[1] == other
    prompt = DRAWING.moved(MOVE).cut(0.6)
    pred = both.predict(prompt)
    assert len(pred.info["rendition_weights"]) == 2
    assert len(pred.strokes) == len(_truth(DRAWING, prompt))
    assert pred.info["between_std"].shape == (pred.steps,) and pred.info["between_std"].max() > 0
    learned = GeoGP().fit(DRAWING).learn(other)
    assert [r.n_strokes for r in learned.renditions] == [3, 3]


def test_checkpoints_carry_drawings(model, tmp_path):
    model.save(tmp_path / "d.pt")
    loaded = GeoGP.load(tmp_path / "d.pt")
    assert loaded.renditions[0] == DRAWING
    prompt = DRAWING.moved(MOVE).cut(0.7)
    assert np.array_equal(loaded.predict(prompt).positions, model.predict(prompt).positions)


def test_a_failed_fit_leaves_the_model_as_it_was(model):
    before = model.renditions[0]
    spatial = Drawing([np.c_[s, np.zeros(len(s))] for s in DRAWING.strokes], DRAWING.gaps)
    with pytest.raises(ValueError, match=r"rendition 2 must have strokes of shape \(T, 2\)"):
        model.fit([DRAWING, spatial])
    assert model.renditions[0] is before


def test_a_drawing_of_short_strokes_only_is_replayed():
    ticks = [np.c_[np.linspace(0, 0.02, 6), np.full(6, 0.01 * i)] for i in range(3)]
    skill = GeoGP().fit(Drawing(ticks, [0.2, 0.2]))
    assert all(m is None for m in skill.stroke_skills[0].models)
    T = Similarity(2.0, 0.3, [1.0, 1.0])
    pred = skill.predict(Drawing([T.apply(ticks[0])], lifted=True))
    assert [len(s) for s in pred.strokes] == [0, 6, 6]
    assert np.allclose(pred.strokes[2], T.apply(ticks[2]), atol=1e-9)


def test_a_prompt_too_short_to_predict_is_refused(model):
    with pytest.raises(ValueError, match="prompt too short"):
        model.predict(Drawing([DRAWING.strokes[0][:2]]))
    with pytest.raises(ValueError, match="does not move"):
        model.predict(Drawing([np.zeros((4, 2))], lifted=True))


def test_a_drawing_saves_without_a_read_only_warning(model, tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.save(tmp_path / "w.pt")
    assert GeoGP.load(tmp_path / "w.pt").renditions[0] == DRAWING
