"""The passive takeover of a word with repeated letters: a word of the compound corpus is
written on the board at a handwriting pace, and the arm finishes it from the operator's
teleoperated first 40 %."""

import copy

import numpy as np
import pytest

from p2a.datasets.demos import DEFAULT_DT, load_demo
from p2a.sim.scenarios.passive import PassiveSettings
from p2a.sim.scenarios.registry import run_passive
from p2a.sim.takeover.settings import SettingError, resolve_settings
from p2a.sim.takeover.setup import TAKEOVER_MODEL, WORD_WIDTH, WRITING_SPEED, board_demo


def test_a_word_is_written_word_width_wide_at_the_writing_pace():
    word = board_demo("word_committee_bold")
    steps = np.linalg.norm(np.diff(word, axis=0), axis=1)
    # the samples miss the outline's extremes by under one step
    assert np.ptp(word, axis=0).max() == pytest.approx(WORD_WIDTH, rel=0.01)
    assert np.median(steps) == pytest.approx(WRITING_SPEED * DEFAULT_DT, rel=1e-6)
    assert np.abs((word.min(axis=0) + word.max(axis=0)) / 2).max() < 1e-3


def test_a_bundled_demo_is_loaded_as_it_is():
    np.testing.assert_array_equal(board_demo("treble_clef"), load_demo("treble_clef"))


def test_the_demo_setting_takes_a_word_and_names_what_it_takes():
    assert resolve_settings(PassiveSettings, {"demo": "word_banana_serif"})["demo"] == "word_banana_serif"
    with pytest.raises(SettingError, match="a word of p2a.datasets.compound_corpus"):
        resolve_settings(PassiveSettings, {"demo": "sequence_five"})   # compound, not a word


def test_the_passive_takeover_finishes_a_word_with_repeated_letters():
    # the app's model and settings, without drawing the demonstration first (its 65 s of
    # simulated drawing), less the wall-clock latency goal, which a loaded machine can miss
    r = run_passive({"demo": "word_committee_bold", "draw_demo": False},
                    model=copy.deepcopy(TAKEOVER_MODEL), goals={"takeover_latency_ms": None})
    m = r.metrics
    assert m["outcome"] == "completed", m["reason"]
    assert m["executed_samples"] == m["prediction_samples"] > 500
    assert m["ink_error_mm"] <= 1.0
    assert m["ink_coverage"] >= 0.95
