"""Compound demonstrations: the progress-aware end test, phase-held experts, the compound corpus."""

import numpy as np
import pytest

from p2a import GeoGP, ProcrustesReplay
from p2a.bench.exact_prefix import exact_prefix_rows, summarise
from p2a.datasets.compound_corpus import (
    COMPOUND_KINDS,
    PEN_LIFT_WORDS,
    compound_corpus,
    compound_names,
    get_compound,
    word_drawing,
    word_outline,
)
from p2a.datasets.corpus import CorpusShape
from p2a.geometry.paths import arc_length_resample
from p2a.model.rollout import end_phase


def test_end_phase_waits_past_the_demo_s_own_pass_by_its_end():
    t = np.linspace(0.0, 1.0, 101)
    line = np.c_[t, np.zeros_like(t)]
    assert end_phase(line, 0.05, 0.9) == 90.0              # no pass: the fixed fraction
    assert end_phase(line, 0.05, None) is None              # never gated
    # out to x = 1, back to 0, out again: the end (x = 1) is passed at sample 100 of 300;
    # with a fraction below that pass the phase waits for the far end of the way back
    there_and_back = np.vstack([line, line[::-1][1:], line[1:]])
    assert end_phase(there_and_back, 0.05, 0.3) == 200.0
    assert end_phase(there_and_back, 0.05, 0.3, past_visits=False) == pytest.approx(90.0)
    # a pass before the fixed fraction leaves it as it is
    assert end_phase(there_and_back, 0.05, 0.8) == pytest.approx(240.0)


def _word(text, n):
    return CorpusShape(text, "word", "dev", arc_length_resample(word_outline(text) * 0.05, n))


def test_a_word_that_passes_its_end_point_early_is_given_back_whole():
    """'world': its last contour (the d's bowl) starts where an earlier stroke passed, 1.9 of
    2 000 samples before the end; the fixed fraction alone stopped there, 13 % short."""
    shape = _word("world", 2000)
    rows = exact_prefix_rows(GeoGP, [shape], fractions=[0.5])
    assert rows[0]["shape_error"] < 1e-3
    assert abs(rows[0]["steps"] - rows[0]["horizon"]) <= 0.01 * rows[0]["horizon"]
    old = exact_prefix_rows(lambda: GeoGP(stop_past_visits=False), [shape], fractions=[0.5])
    assert old[0]["steps"] < 0.9 * old[0]["horizon"]       # the pass stops the old rule


def test_repeated_letters_do_not_send_a_long_rollout_to_the_other_occurrence():
    """'hello' and 'letter' at 2 000 samples (local experts): the l's and t's pass within
    1 mm of each other, so a window-based state alone cannot tell the two occurrences apart."""
    rows = exact_prefix_rows(GeoGP, [_word("hello", 2000), _word("letter", 2000)], fractions=[0.3])
    for r in rows:
        assert r["shape_error"] < 1e-3 and abs(r["steps"] - r["horizon"]) <= 5, r


def test_compound_corpus_is_deterministic_split_and_long():
    names = compound_names()
    assert len(names) >= 30 and len(set(names)) == len(names)
    shapes = compound_corpus(kinds=["word", "sequence"])
    assert {s.kind for s in shapes} == {"word", "sequence"}
    assert {s.half for s in shapes} == {"dev", "test"}
    assert all(2000 <= len(s.points) <= 20000 for s in shapes)
    assert {s.points.shape[1] for s in shapes} == {2, 3}
    again = get_compound(shapes[0].name)
    assert np.array_equal(again.points, shapes[0].points)
    assert set(COMPOUND_KINDS) == {s.kind for s in compound_corpus()}
    with pytest.raises(ValueError, match="unknown compound demo 'nope'"):
        get_compound("nope")
    with pytest.raises(ValueError, match="unknown font"):
        word_outline("a", font="comic")


def test_compound_exact_prefixes_on_a_word_a_3d_sequence_and_a_pass():
    shapes = [get_compound(n) for n in ("word_assess_mono", "sequence_space_four", "passes_rosette_five")]
    rows = exact_prefix_rows(GeoGP, shapes, fractions=[0.5])
    s = summarise(rows)
    assert s["worst_shape_error"] < 0.005 and s["worst_length_error"] < 0.03
    replay = summarise(exact_prefix_rows(ProcrustesReplay, shapes, fractions=[0.5]))
    assert replay["worst_shape_error"] < 1e-6                 # the peer replays: exact by construction


def test_experts_start_where_the_alignment_matched():
    from p2a.gp.experts import LocalExperts

    rng = np.random.default_rng(0)
    X = np.cumsum(rng.normal(size=(900, 3)), axis=0) / 10
    ex = LocalExperts(X, X[:, :2], np.ones((2, 3)), np.ones(2), np.full(2, 1e-3), ("rbf", None),
                      size=100, overlap=25)
    far = ex.stepper(phase=850)
    far.mean_one_nearest(X[10])             # the input lies in the first expert ...
    assert far.used == [int(ex.expert_of(850))]   # ... but the step is the matched place's
    near = ex.stepper()
    near.mean_one_nearest(X[10])
    assert near.used == [int(ex.expert_of(ex.nearest(X[10])[0]))]


# --------------------------------------------------------------------------- words with pen lifts


def _steps(stroke):
    return np.linalg.norm(np.diff(stroke, axis=0), axis=1)


def _at_pen_speed(d, step):
    """Samples ``step`` apart along each contour: a chord across a corner is shorter, never longer."""
    steps = np.concatenate([_steps(s) for s in d.strokes])
    assert steps.max() <= step * (1 + 1e-9) and np.median(steps) == pytest.approx(step)


def test_the_i_in_it_has_a_dot_stroke_after_its_stem():
    d = word_drawing("it")
    stem, dot, t = d.strokes
    assert d.n_strokes == 3 and len(d.gaps) == 2 and all(g > 0.2 for g in d.gaps)
    assert dot[:, 1].min() > stem[:, 1].max()                   # the dot sits above the stem
    assert np.ptp(dot, axis=0).max() < 0.3 * np.ptp(stem, axis=0).max()   # and is small
    assert len(dot) < len(stem) < len(t)
    assert t[:, 0].min() > stem[:, 0].max()                     # the t comes after the i
    for s in d.strokes:                                         # each contour drawn closed
        assert np.array_equal(s[0], s[-1])


def test_word_drawings_are_sized_like_the_corpus_words_and_sampled_at_a_pen_speed():
    for word in PEN_LIFT_WORDS:
        d = word_drawing(word)
        assert d.n_strokes >= 2 and d.dim == 2, word
        # the outline's box: the samples may cut a corner by less than a step
        size = np.ptp(d.points, axis=0).max()
        assert 0.05 * len(word) - 0.002 < size <= 0.05 * len(word) + 1e-12
        assert np.abs(d.points.max(axis=0) + d.points.min(axis=0)).max() < 0.002   # centred
        _at_pen_speed(d, 0.04 * 0.05)                                # 4 cm/s at 20 Hz
        assert all(g == round(g, 3) for g in d.gaps)
    assert word_drawing("i").n_strokes == 2
    assert word_drawing("join").n_strokes == 7                   # j, its dot, o and its hole, i, dot, n


def test_word_drawing_follows_the_outline_and_its_options():
    d = word_drawing("ti", size=0.2, pen_speed=0.1, rate=50.0)
    assert np.ptp(d.points, axis=0).max() == pytest.approx(0.2, abs=0.002)
    _at_pen_speed(d, 0.1 / 50.0)
    outline = word_outline("ti")                                # the same contours, scaled
    box = lambda p: np.ptp(p, axis=0)                           # noqa: E731
    np.testing.assert_allclose(box(d.points) / box(d.points).max(), box(outline) / box(outline).max())
    # a longer gap for a longer pen-up move: the t to the i's stem, then the stem to its dot
    moves = [np.linalg.norm(b[0] - a[-1]) for a, b in zip(d.strokes, d.strokes[1:])]
    assert (moves[0] < moves[1]) == (d.gaps[0] < d.gaps[1])


def test_word_drawing_refuses_what_it_cannot_write():
    with pytest.raises(ValueError, match="unknown font"):
        word_drawing("it", font="comic")
    with pytest.raises(ValueError, match="something to write"):
        word_drawing("  ")
    with pytest.raises(ValueError, match="pen_speed"):
        word_drawing("it", pen_speed=0)
    with pytest.raises(ValueError, match="size"):
        word_drawing("it", size=-1)

