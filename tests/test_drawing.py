"""p2a.Drawing: strokes with pen-up gaps, validated, immutable, cut by arc length."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from p2a import Drawing, Similarity
from p2a.drawing import as_drawing

BAR = np.c_[np.linspace(0.0, 1.0, 11), np.zeros(11)]
DOT = np.array([[0.5, 0.3], [0.5, 0.32]])


def test_a_drawing_keeps_its_strokes_and_gaps():
    d = Drawing([BAR, DOT], gaps=[0.25])
    assert d.n_strokes == 2 and d.dim == 2 and len(d) == 13 and d.gaps == (0.25,)
    assert np.allclose(d.stroke_lengths, [1.0, 0.02]) and d.arc_length == pytest.approx(1.02)
    assert d.points.shape == (13, 2) and not d.lifted


@pytest.mark.parametrize("strokes, gaps, message", [
    ([], None, "at least one stroke"),
    (BAR, None, "list of strokes"),
    ([BAR, np.zeros((3, 3))], None, r"stroke 2 must have shape \(T, 2\)"),
    ([BAR, [[np.nan, 0.0]]], None, "stroke 2 contains NaN"),
    ([BAR, DOT], [0.1, 0.2], "need 1 pen-up gaps, got 2"),
    ([BAR, DOT], [-1.0], "pen-up gap 1 must be a positive number"),
])
def test_bad_drawings_are_refused(strokes, gaps, message):
    with pytest.raises(ValueError, match=message):
        Drawing(strokes, gaps)


def test_a_drawing_is_immutable_and_pickles():
    d = Drawing([BAR, DOT], [0.1], lifted=True)
    with pytest.raises(AttributeError):
        d.gaps = ()
    with pytest.raises(ValueError):
        d.strokes[0][0, 0] = 5.0
    assert pickle.loads(pickle.dumps(d)) == d
    assert d != Drawing([BAR, DOT], [0.1])


def test_cut_by_arc_length_inside_a_stroke_and_at_a_lift():
    d = Drawing([BAR, DOT, BAR + [0.0, 1.0]], [0.1, 0.2])
    inside = d.cut(0.25)                       # 0.505 of 2.02: inside the first bar
    assert inside.n_strokes == 1 and len(inside.strokes[0]) == 7 and not inside.lifted
    at_lift = d.cut(1.02 / 2.02)               # the first bar and the dot, whole
    assert at_lift.n_strokes == 2 and at_lift.lifted and at_lift.gaps == (0.1,)
    assert d.cut(1.0) == Drawing(d.strokes, d.gaps, lifted=True)
    with pytest.raises(ValueError, match="fraction"):
        d.cut(0.0)


def test_moved_maps_every_stroke():
    T = Similarity(2.0, 0.5, [1.0, -1.0])
    d = Drawing([BAR, DOT], [0.1]).moved(T)
    assert np.allclose(d.strokes[1], T.apply(DOT)) and d.gaps == (0.1,)


def test_as_drawing_takes_one_array_as_one_stroke():
    one = as_drawing(BAR)
    assert one.n_strokes == 1 and np.array_equal(one.strokes[0], BAR)
    with pytest.raises(ValueError, match=r"\(T, 3\)"):
        as_drawing(Drawing([BAR]), dim=3)


def test_one_stroke_predictors_take_a_one_stroke_drawing_and_name_a_longer_one():
    from p2a import ProcrustesReplay
    from p2a.datasets.demos import load_demo

    s = load_demo("s")
    replay = ProcrustesReplay().fit(Drawing([s]))
    assert np.array_equal(replay.predict(Drawing([s[:50]])).positions, replay.predict(s[:50]).positions)
    with pytest.raises(ValueError, match="prompt is a drawing of 2 strokes; this takes one stroke"):
        replay.predict(Drawing([s[:50], s[60:70]]))
