"""Compound demonstrations: the progress-aware end test, phase-held experts, the compound corpus."""

import numpy as np
import pytest

from p2a import GeoGP, ProcrustesReplay
from p2a.bench.exact_prefix import exact_prefix_rows, summarise
from p2a.datasets.compound_corpus import (
    COMPOUND_KINDS,
    compound_corpus,
    compound_names,
    get_compound,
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
