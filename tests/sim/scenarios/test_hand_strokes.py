"""The active scenario's hand writing a drawing of several strokes: it writes ``hand.speed``
times the drawing's pace, but lifts the pen, carries it across and lands it as fast as the
travel settings say (a hand that wrote 4x faster and also travelled 4x faster landed the pen
centimetres behind itself, and the prompt's strokes missed the drawing's)."""

from types import SimpleNamespace

import numpy as np
import pytest

from p2a.drawing import Drawing
from p2a.sim.network.teleop import TeleOperator
from p2a.sim.scenarios.active import _hand_path
from p2a.sim.takeover.strokes import APPROACH, APPROACH_SPEED

TRAVEL = dict(lift=0.02, speed=0.08)


def _path(hand_speed: float, dt: float = 0.05):
    bar = np.c_[np.linspace(0.0, 0.03, 31), np.zeros(31)]
    setup = SimpleNamespace(scenario=dict(sample_dt=dt, release_fraction=0.5,
                                          hand=dict(speed=hand_speed)),
                            drawing=Drawing([bar, bar + [0.0, 0.05]]), intended=None)
    world = SimpleNamespace(desired=np.zeros(3), cfg=SimpleNamespace(travel=TRAVEL),
                            board=SimpleNamespace(touch_tolerance=1e-3))
    knots, fraction = _hand_path(setup, world)
    return knots, fraction, TeleOperator(knots, dt, speed=hand_speed).dt


@pytest.mark.parametrize("hand_speed", [1.0, 4.0])
def test_the_hand_travels_and_lands_at_the_travel_pace_however_fast_it_writes(hand_speed):
    knots, _, step = _path(hand_speed)
    air = knots[:, 2] > 0
    v = np.linalg.norm(np.diff(knots, axis=0), axis=1) / step
    travel = v[air[:-1] | air[1:]]
    assert travel.max() <= 2 * TRAVEL["speed"]           # eased: twice the mean at most
    down = np.diff(knots[:, 2]) < 0
    landing = v[(knots[:-1, 2] <= APPROACH + 1e-12) & air[:-1] & down]
    assert landing.max() == pytest.approx(APPROACH_SPEED, rel=1e-6)
    assert (np.count_nonzero(air) + 1) * step >= 3 * 0.6   # up, across, down: 0.6 s each


def test_the_hand_writes_at_its_speed_and_lets_go_at_the_same_share_of_the_ink():
    slow, f1, dt1 = _path(1.0)
    fast, f4, dt4 = _path(4.0)
    on = fast[:, 2] == 0
    assert np.linalg.norm(np.diff(fast[on][1:6, :2], axis=0), axis=1) / dt4 == pytest.approx(0.02 * 4)
    at = [int(round(f * (len(k) - 1))) for f, k in ((f1, slow), (f4, fast))]
    assert np.allclose(slow[at[0]], fast[at[1]])          # the same point of the drawing
