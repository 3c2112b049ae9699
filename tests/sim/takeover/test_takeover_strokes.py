"""Strokes on the board with the pen lifted between them: the knots, which segments have the
pen down, the prompt's strokes as measured, and the ink judged stroke by stroke."""

import numpy as np
import pytest

from p2a.drawing import Drawing
from p2a.sim.physics.whiteboard import Ink, Whiteboard
from p2a.sim.takeover.outcome import Goals, judge
from p2a.sim.takeover.outcome import Stop as _Stop
from p2a.sim.takeover.stroke_ink import stray_ink_mm, stroke_metrics, takeover_stroke
from p2a.sim.takeover.strokes import (
    APPROACH,
    TRAVEL,
    StrokeRecorder,
    down_fraction_index,
    split_at,
    stroke_path,
    travel_knots,
)


def _bar(x0, x1, y=0.0, n=11):
    return np.c_[np.linspace(x0, x1, n), np.full(n, y)]


STROKES = [_bar(0.0, 0.05), _bar(0.0, 0.05, 0.03), np.array([[0.025, 0.05]])]   # "="  and a dot


def _path(clearance=0.02, strokes=STROKES):
    return stroke_path(np.zeros(3), strokes, clearance, speed=0.08, dt=0.05)


def test_between_strokes_every_knot_is_above_the_board_up_to_the_clearance():
    p = _path()
    air = p.stroke == TRAVEL
    assert air.sum() > 20 and np.all(p.knots[air, 2] > 0)
    assert p.knots[:, 2].max() == pytest.approx(0.02)
    assert np.all(p.knots[~air, 2] == 0.0)              # stroke knots are on the board
    assert p.n_strokes == 3


def test_the_pen_leaves_and_meets_the_board_vertically_and_slowly():
    p = _path()
    up = np.nonzero(np.diff((p.stroke == TRAVEL).astype(int)) == 1)[0]     # last knot on board
    for i in up:                       # a dwell on the stroke's end, then straight up
        np.testing.assert_array_equal(p.knots[i - 1], p.knots[i])
        np.testing.assert_allclose(p.knots[i + 1, :2], p.knots[i, :2], atol=1e-12)
    down = np.nonzero(np.diff((p.stroke == TRAVEL).astype(int)) == -1)[0] + 1   # landing
    for i in down:                     # straight down, the last millimetres slowly, then a dwell
        np.testing.assert_allclose(p.knots[i - 1, :2], p.knots[i, :2], atol=1e-12)
        assert p.knots[i - 1, 2] <= APPROACH
        np.testing.assert_array_equal(p.knots[i], p.knots[i + 1])


def test_only_segments_within_a_stroke_have_the_pen_down():
    p = _path()
    down = p.down
    both_on = (p.knots[:-1, 2] == 0) & (p.knots[1:, 2] == 0)
    assert np.all(both_on[down])
    # the segments that touch the air are all pen-up
    assert not np.any(down[(p.knots[:-1, 2] > 0) | (p.knots[1:, 2] > 0)])
    assert (~down).sum() > 20


def test_no_clearance_slides_the_pen_across_the_board():
    p = _path(clearance=0.0)
    assert np.all(p.knots[:, 2] == 0.0) and (~p.down).sum() > 0


def test_a_stroke_that_continues_from_the_held_pen_needs_no_travel_and_an_empty_one_does():
    on = stroke_path(np.zeros(3), [_bar(0.0, 0.05)], 0.02, 0.08, 0.05)
    assert on.down.all() and on.n_strokes == 1
    after_lift = stroke_path(np.zeros(3), [np.zeros((0, 2)), _bar(0.0, 0.05, 0.03)], 0.02,
                             0.08, 0.05)
    assert after_lift.stroke[0] == TRAVEL and after_lift.knots[:, 2].max() == pytest.approx(0.02)
    assert set(after_lift.source[after_lift.source >= 0]) == set(range(11))


def test_travel_starts_from_a_pen_already_in_the_air():
    k = travel_knots([0.0, 0.0, 0.03], [0.05, 0.0], clearance=0.02, speed=0.08, dt=0.05)
    assert k[:, 2].max() == pytest.approx(0.03) and k[-1].tolist() == [0.05, 0.0, 0.0]
    with pytest.raises(ValueError, match="speed > 0"):
        travel_knots([0, 0, 0], [1, 0], clearance=0.02, speed=0.0, dt=0.05)


def test_segment_speed_keeps_the_gates_speed_on_pen_down_segments_only():
    p = _path()
    speed = np.full(len(np.concatenate(STROKES)), 0.5)
    s = p.segment_speed(speed)
    assert np.all(s[~p.down] == 1.0)
    assert np.all(s[p.down & (p.source[1:] >= 0)] == 0.5)


def test_split_at_cuts_the_strokes_at_the_executable_prefix():
    assert split_at([3, 4, 2], 9) == [(0, 3), (3, 7), (7, 9)]
    assert split_at([3, 4, 2], 5) == [(0, 3), (3, 5)]
    assert split_at([0, 4], 2) == [(0, 0), (0, 2)]


@pytest.mark.parametrize("fraction", [0.2, 0.5, 0.75, 1.0])
def test_the_cut_by_inked_length_is_where_the_drawing_is_cut(fraction):
    d = Drawing(STROKES[:2])
    p = stroke_path(np.zeros(3), d.strokes, 0.02, 0.08, 0.05)
    i = down_fraction_index(p, fraction)
    cut = d.cut(fraction)
    assert p.stroke[i] == cut.n_strokes - 1
    np.testing.assert_allclose(p.knots[i, :2], cut.strokes[-1][-1], atol=1e-12)


def test_the_recorder_ends_a_stroke_only_when_the_pen_is_lifted():
    rec = StrokeRecorder()
    assert rec.drawing().shape == (0, 2)
    for t, s, lifted in ((0.0, [0, 0], False), (0.05, None, False), (0.1, [1, 0], False),
                         (0.15, None, True), (0.5, None, True), (0.6, [5, 0], False)):
        rec.add(t, s, lifted)
    d = rec.drawing()
    assert [len(s) for s in d.strokes] == [2, 1] and d.gaps == (pytest.approx(0.5),)


def test_stroke_metrics_judge_each_stroke_against_the_true_drawing():
    d = Drawing(STROKES[:2])
    ink = _bar(0.0, 0.05, n=500)                       # the first stroke only
    m = stroke_metrics(ink, d, (0, 0), tolerance=0.002)
    assert m["stroke_coverage"] == [1.0, 0.0] and m["continuation_stroke_coverage"] == [1.0, 0.0]
    assert m["stroke_ink_error_mm"][1] is None and m["ink_error_mm"] < 1e-9
    # the jump between strokes is not part of the drawing: half of it covered, not more
    assert m["ink_coverage"] == pytest.approx(0.5, abs=0.02)
    # from the second stroke on (a takeover at the lift), nothing is covered
    assert stroke_metrics(ink, d, (1, 0), 0.002)["ink_coverage"] == 0.0


def test_the_continuation_starts_at_the_next_stroke_when_the_prompt_ended_at_a_lift():
    d = Drawing(STROKES[:2])
    assert takeover_stroke(d, 1, [0.05, 0.0]) == (1, 0)
    assert takeover_stroke(d, 2, [0.02, 0.03]) == (1, 4)
    assert takeover_stroke(d, 0, None) == (0, 0)


def test_stray_ink_is_the_length_of_ink_laid_in_the_lift_phase():
    board = Whiteboard()
    ink = Ink(board)
    ink.record(board.to_world([[0.0, 0.0]])[0], "lift")        # a touch where the pen lifts
    ink.record(board.to_world([[0.01, 0.0]])[0], "auto")
    assert stray_ink_mm(ink, "lift") == 0.0
    for u in np.linspace(0.02, 0.03, 51):
        ink.record(board.to_world([[u, 0.0]])[0], "lift")
    assert stray_ink_mm(ink, "lift") == pytest.approx(10.0)


def test_a_run_is_completed_only_if_every_stroke_was_drawn_and_no_ink_strayed():
    done = _Stop("done", "executed the whole continuation")
    ok = dict(ink_error_mm=0.2, ink_coverage=1.0, stray_ink_mm=0.1,
              continuation_stroke_coverage=[None, 1.0])
    assert judge(done, ok, Goals()).outcome == "completed"
    v = judge(done, dict(ok, continuation_stroke_coverage=[None, 0.3]), Goals())
    assert v.outcome == "held" and "stroke 2 of 2 coverage 0.30 < 0.95" in v.reason
    # the strokes the operator drew before the takeover are theirs, not the arm's
    assert judge(done, dict(ok, stroke_coverage=[0.5, 1.0]), Goals()).outcome == "completed"
    v = judge(done, dict(ok, stray_ink_mm=4.0), Goals())
    assert v.outcome == "held" and "stray ink 4.00 mm > 1 mm" in v.reason
