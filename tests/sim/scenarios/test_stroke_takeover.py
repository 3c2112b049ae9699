"""The takeover of a drawing of several strokes: the operator lifts the pen between the
prompt's strokes, the arm lifts it between the continuation's, and the ink is judged stroke
by stroke (stray ink while the pen should be up, each stroke's coverage)."""

import copy
import dataclasses

import numpy as np
import pytest

from p2a.datasets.demos import resample
from p2a.drawing import Drawing
from p2a.geometry.similarity import Similarity
from p2a.sim.physics.whiteboard import distance_to_polyline
from p2a.sim.scenarios.registry import get
from p2a.sim.takeover.setup import TAKEOVER_MODEL, similarity


class _Prediction:
    """What the model side gives for a prompt of several strokes (the rest of the prompt's
    stroke, then each remaining stroke), from a model that knows the drawing."""

    def __init__(self, strokes, tube):
        self.strokes = tuple(np.asarray(s, float).reshape(-1, 2) for s in strokes)
        self.positions = np.concatenate(self.strokes)
        self._tube = tube
        self.transform = Similarity(1.0, 0.0, [0.0, 0.0])
        self.stop_reason, self.tube_inputs, self.calibration = "converged", None, None
        self.info = {"pen_up": [0.3] * (len(self.strokes) - 1)}

    def tube(self, level):
        return self._tube(len(self.positions))


class _Oracle:
    """A stand-in model that continues the intended drawing exactly where the prompt ended."""

    def __init__(self, drawing, tube=lambda n: np.full(n, 1e-3)):
        self.drawing, self.tube = drawing, tube

    def fit(self, demo):
        self.demo = demo
        return self

    def predict(self, prompt, max_steps=None):
        k = prompt.n_strokes - 1
        s = self.drawing.strokes[k]
        j = int(np.argmin(np.linalg.norm(s - prompt.strokes[-1][-1], axis=1)))
        strokes, left = [s[j + 1:], *self.drawing.strokes[k + 1:]], max_steps
        if left:
            cut = []
            for st in strokes:
                if left <= 0 and cut:
                    break
                cut.append(st[:left])
                left -= len(cut[-1])
            strokes = cut
        return _Prediction(strokes, self.tube)


def _letter(speed=0.04, dt=0.05) -> Drawing:
    """A three-stroke "A", 8 cm tall: two legs meeting at the apex, then the bar."""
    a, b, c = np.array([-0.04, -0.04]), np.array([0.0, 0.04]), np.array([0.04, -0.04])
    legs = [np.array([a, b]), np.array([b, c]), np.array([[-0.02, 0.0], [0.02, 0.0]])]
    return Drawing([resample(leg, pen_speed=speed, dt=dt) for leg in legs], [0.3, 0.4])


def _setup(drawing, scenario=None, oracle=True, **travel):
    """A passive takeover of ``drawing`` (prepared with a bundled demo, then given it)."""
    setup = get("passive").prepare(dict({"demo": "s", "draw_demo": False}, **(scenario or {})),
                                   goals={"takeover_latency_ms": None},
                                   model=copy.deepcopy(TAKEOVER_MODEL))
    demo = similarity(drawing, at=setup.scenario["demo_at"])
    intended = similarity(demo, **setup.scenario["intended"])
    world = dataclasses.replace(setup.world, travel={**setup.world.travel, **travel})
    return dataclasses.replace(setup, demos={"demo": demo}, intended=intended.points,
                               drawing=intended, world=world,
                               model=_Oracle(intended) if oracle else setup.model)


@pytest.fixture(scope="module")
def mid_second_stroke():
    """The link cut in the second stroke: the prompt has two strokes, the arm draws two."""
    setup = _setup(_letter(), {"cut_fraction": 0.6})
    return setup, get("passive").run(setup)


def test_the_operators_prompt_has_the_strokes_drawn_before_the_cut(mid_second_stroke):
    setup, r = mid_second_stroke
    prompt = r.extra["prompt_drawing"]
    assert prompt.n_strokes == 2 and r.metrics["prompt_strokes"] == 2
    # the second stroke of the prompt lies on the intended second stroke, not on the first
    first, second = setup.drawing.strokes[:2]
    assert distance_to_polyline(prompt.strokes[1], second).max() < 1e-3
    assert distance_to_polyline(prompt.strokes[1][-1:], first).min() > 1e-2


def test_the_arm_lifts_the_pen_between_strokes_and_lays_no_stray_ink(mid_second_stroke):
    _, r = mid_second_stroke
    m = r.metrics
    assert m["outcome"] == "completed", m["reason"]
    assert m["stray_ink_mm"] <= 0.5
    assert m["continuation_from_stroke"] == 2 and m["strokes"] == 3
    assert min(m["stroke_coverage"]) >= 0.95 and m["ink_error_mm"] <= 1.0
    travel = r.extra["travel"]
    assert np.isfinite(travel).all(axis=1).sum() > 10      # the commanded travel, for the picture
    assert r.ink.strokes("auto") and len(r.ink.strokes("auto")) >= 2


def test_with_the_lift_disabled_the_pen_drags_ink_between_strokes():
    # a "lift" within the board's touch tolerance: the pen never leaves the board
    setup = _setup(_letter(), {"cut_fraction": 0.6}, lift=0.0005)
    m = get("passive").run(setup).metrics
    assert m["stray_ink_mm"] > 10.0
    assert m["outcome"] == "held" and any(g.startswith("stray ink") for g in m["goals_missed"])


def test_a_gate_that_holds_in_a_later_stroke_names_the_strokes_not_drawn():
    setup = _setup(_letter(), {"cut_fraction": 0.6})
    wide = lambda n: np.r_[np.full(n - 25, 1e-3), np.full(25, 1.0)]   # noqa: E731
    setup = dataclasses.replace(setup, model=_Oracle(setup.drawing, tube=wide))
    m = get("passive").run(setup).metrics
    assert m["outcome"] == "held" and m["stop_reason"] == "gated"
    assert "held in stroke 2 of 3, stroke 3 not drawn" in m["reason"]
    assert m["stroke_coverage"][0] == pytest.approx(1.0, abs=0.05)
    assert m["continuation_stroke_coverage"][2] < 0.5      # only where the bar meets a leg


def test_the_fitted_model_completes_a_letter_of_three_strokes():
    # GeoGP fitted on the drawing predicts the rest of the prompt's stroke and the strokes after
    setup = _setup(_letter(), {"cut_fraction": 0.6}, oracle=False)
    r = get("passive").run(setup)
    m = r.metrics
    assert m["outcome"] == "completed", m["reason"]
    assert m["ink_error_mm"] <= 1.0 and m["ink_coverage"] >= 0.95
    assert m["stray_ink_mm"] <= 1.0 and min(m["stroke_coverage"]) >= 0.95
