"""Drawings of several strokes in the GUI: lifting the pen continues the drawing, a pause or
Enter ends it, and a prompt of several strokes is classified and completed stroke by stroke."""

from __future__ import annotations

import numpy as np
import pytest

from p2a.drawing import Drawing

LEFT, RIGHT = 1, 3


def _runs(line):
    """The pieces of a NaN-separated polyline."""
    bad = np.isnan(line[:, 0])
    cuts = np.flatnonzero(bad)
    return [p[~np.isnan(p[:, 0])] for p in np.split(line, cuts) if (~np.isnan(p[:, 0])).any()]


def _teach_ka(app, drv, ka):
    drv.strokes(ka, LEFT, end=False)
    drv.key("t")
    drv.key("m")
    drv.type("ka")
    drv.key("enter")


def test_lifting_the_pen_continues_the_demo_and_t_learns_a_drawing(make_app, ka, clock):
    app, drv = make_app()
    app.clock = clock
    drv.strokes(ka, LEFT, end=False)
    assert app.drawing is not None and app.drawing.n_strokes == 3 and not app.drawing.down
    assert "so far; draw on, or Enter" in app.message
    shown = app.view.pending.get_xydata()
    assert np.isnan(shown[:, 0]).sum() == 2          # no ink across the two pen-up moves
    drv.key("t")                                     # t ends the drawing and trains it
    assert app.drawing is None and app.library.names == ["skill1"]
    assert "in 3 strokes" in app.message
    demo = app.demos["skill1"]
    assert isinstance(demo, Drawing) and demo.n_strokes == 3
    assert len(_runs(app.view.skill_lines["skill1"].get_xydata())) == 3
    np.testing.assert_allclose(app.view.skill_labels["skill1"].get_position(), ka[0][0], atol=1e-9)


def test_a_pause_with_the_pen_up_ends_the_drawing(make_app, ka, clock):
    app, drv = make_app(end_pause_s=0.5)
    app.clock = clock
    drv.stroke(ka[0], LEFT, end=False)
    clock.now += 0.4                                  # shorter than the pause: same drawing
    drv.stroke(ka[1], LEFT, end=False)
    assert app.drawing.n_strokes == 2 and app.drawing.gaps == [pytest.approx(0.4)]
    clock.now += 0.3
    app.check_pause()                                 # the timer fired early: still open
    assert app.drawing is not None and app.pending is None
    clock.now += 0.25
    app.check_pause()                                 # 0.55 s with the pen up: ended
    assert app.drawing is None and app.pending.n_strokes == 2
    assert "demo for 'skill1'" in app.message and "in 2 strokes" in app.message
    clock.now += 5.0                                  # a timer that never fired (Agg):
    drv.stroke(ka[2], LEFT, end=False)                # the next press starts a new drawing
    clock.now += 5.0
    drv.stroke(ka[0], LEFT, end=False)
    assert app.drawing.n_strokes == 1 and app.pending.n_strokes == 1


def test_enter_ends_a_drawing_and_says_so_when_there_is_none(make_app, ka):
    app, drv = make_app()
    drv.key("enter")
    assert app.message.startswith("Enter ends a drawing: there is none open")
    drv.stroke(ka[0][:1], RIGHT)                      # a click: a dot, no prompt
    assert "that was a dot, not a prompt" in app.message and app.prompt is None
    drv.strokes([ka[0], ka[0][:1]], LEFT, end=False)   # a dot after a stroke is a stroke (an i-dot)
    assert app.drawing.n_strokes == 2
    drv.key("enter")
    assert app.pending.n_strokes == 2
    assert [len(s) for s in app.pending.value(app.cfg.pen_speed, app.cfg.dt).strokes][1] == 1


def test_the_other_button_ends_the_open_drawing(make_app, ka):
    app, drv = make_app()
    drv.strokes(ka[:2], LEFT, end=False)
    drv.stroke(ka[2], RIGHT, end=False)               # a prompt now: the demo has ended
    assert app.pending.n_strokes == 2 and app.drawing.kind == "prompt"


def test_live_completion_of_a_prompt_of_several_strokes(make_app, ka, moved):
    app, drv = make_app()
    _teach_ka(app, drv, ka)
    assert app.library.names == ["ka"]
    seen = []
    real = app.completer.complete

    def spy(prompt, *a, **k):
        seen.append(prompt)
        return real(prompt, *a, **k)

    app.completer.complete = spy
    prompt = [moved.apply(s) for s in ka]
    drv.stroke(prompt[0], RIGHT, end=False)
    assert all(isinstance(p, np.ndarray) for p in seen)      # one stroke: the plain array
    drv.stroke(prompt[1][:20], RIGHT, release=False)          # pen down in stroke 2
    live = seen[-1]
    assert isinstance(live, Drawing) and live.n_strokes == 2 and not live.lifted
    assert app.completion.skill == "ka" and app.message.endswith("...")
    drv._mouse("button_release_event", prompt[1][19], RIGHT)
    assert seen[-1].lifted and app.drawing is not None       # pen up: the drawing goes on
    assert "(pen up)" in app.message
    drv.stroke(prompt[2][:15], RIGHT, end=False)             # stroke 3 continues the prompt
    assert seen[-1].n_strokes == 3 and app.drawing.n_strokes == 3
    n = len(seen)
    drv.key("enter")                                         # ended: completed in full
    assert len(seen) == n + 1 and app.drawing is None and not app.message.endswith("...")
    assert app.completion.drawing.n_strokes == 3 and app.completion.skill == "ka"


def test_a_completion_is_drawn_stroke_by_stroke(make_app, ka, moved):
    app, drv = make_app()
    _teach_ka(app, drv, ka)
    prompt = [moved.apply(s) for s in ka]
    drv.strokes(prompt[:2], RIGHT)                    # two whole strokes, then Enter
    comp = app.completion
    assert comp is not None and comp.skill == "ka" and comp.drawing.n_strokes == 2
    assert comp.drawing.lifted and not app.message.endswith("...")
    ink, travel = comp.pieces
    assert len(ink) == 2 and len(travel) == 1         # nothing more of stroke 2, then stroke 3
    third = ink[1]
    target = moved.apply(ka[2])
    assert np.linalg.norm(third[0] - target[0]) < 0.005
    assert np.linalg.norm(third[-1] - target[-1]) < 0.005
    line = app.view.completion.get_xydata()
    assert np.isnan(line[:, 0]).any()                 # no line across the pen-up move
    steps = [np.linalg.norm(np.diff(r, axis=0), axis=1).max(initial=0) for r in _runs(line)]
    assert max(steps) < 0.005
    hop = app.view.travel.get_xydata()
    assert hop.shape == (2, 2) and np.linalg.norm(hop[1] - hop[0]) > 0.01   # shown dotted
    np.testing.assert_allclose(app.view.stop.get_xydata()[0], third[-1])
    assert app.view.bands.get_visible()               # the third stroke's tube
    assert "in 2 strokes" in app.view.info.get_text()


def test_one_stroke_skills_still_complete_beside_a_drawing(make_app, ka, alpha, moved):
    app, drv = make_app()
    _teach_ka(app, drv, ka)
    drv.key("n")
    drv.stroke(alpha, LEFT)
    drv.key("t")
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    assert app.completion.skill == "skill1" and app.completion.drawing is None
    assert len(app.completion.pieces[0]) == 1 and not app.view.travel.get_xydata().size


def test_session_keeps_drawings_of_several_strokes(make_app, ka, moved):
    app, drv = make_app()
    _teach_ka(app, drv, ka)
    drv.strokes([moved.apply(s) for s in ka[:2]], RIGHT)
    before = app.completion.prediction.positions.copy()
    drv.strokes(ka, LEFT)                             # an untrained demo of three strokes
    drv.key("s", "c")
    assert app.library.names == [] and app.pending is None
    drv.key("l")
    assert app.library.names == ["ka"] and isinstance(app.demos["ka"], Drawing)
    assert app.demos["ka"].n_strokes == 3 and app.pending.n_strokes == 3
    assert app.prompt.n_strokes == 2
    np.testing.assert_allclose(app.completion.prediction.positions, before, atol=1e-12)
