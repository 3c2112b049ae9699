"""A rollout from another person's prompt that never comes near the demonstration's end point
(as mapped into the prompt's frame) is cut back to where its own phase reached the end."""

import numpy as np
import pytest

from p2a import GeoGP
from p2a.bench.people import prediction_cases
from p2a.datasets.omniglot import load_omniglot
from p2a.metrics import shape_error


@pytest.fixture(scope="module")
def greek_cases():
    return prediction_cases(load_omniglot(), "dev", [0.5], drawers=[2, 8, 14], alphabets=["Greek"])


def test_a_rollout_that_ran_to_the_guard_ends_where_its_phase_reached_the_demo_end(greek_cases):
    ran_on, better = 0, 0
    for case in greek_cases:
        before = GeoGP(stop_phase_end=False).fit(case.demo).predict(case.prompt)
        after = GeoGP().fit(case.demo).predict(case.prompt)
        if before.stop_reason != "max_steps":     # the rule only reads rollouts that ran on
            assert after.stop_reason == before.stop_reason
            assert np.array_equal(after.positions, before.positions)
            continue
        ran_on += 1
        assert after.stop_reason == "phase_end" and 0 < after.steps < before.steps
        assert np.allclose(after.positions, before.positions[:after.steps])   # cut, not redrawn
        better += shape_error(case.truth, after.positions) < shape_error(case.truth, before.positions)
    assert ran_on >= 5 and better >= 0.8 * ran_on


def test_a_capped_prediction_or_the_paper_preset_keeps_max_steps(greek_cases):
    case = next(c for c in greek_cases if GeoGP(stop_phase_end=False).fit(c.demo)
                .predict(c.prompt).stop_reason == "max_steps")
    model = GeoGP().fit(case.demo)
    assert model.predict(case.prompt, max_steps=400).stop_reason == "max_steps"
    assert GeoGP(preset="paper").config.stop_phase_end is False
