"""The tube gate: slow where the tube is wide, hold where it is too wide."""

import numpy as np
import pytest

from p2a.sim.takeover.continuation import execute
from p2a.sim.takeover.gate import Gate, retime, skill_size
from p2a.sim.takeover.reach import check_path


def test_gate_slows_linearly_then_holds():
    g = Gate(slow_fraction=0.1, max_fraction=0.3, min_speed=0.2)
    f = np.array([0.05, 0.1, 0.2, 0.3, 0.31, 0.1])
    d = g.decide(f * 0.5, size=0.5)
    assert d.executable == 4 and d.held                  # holds before the first > 0.3
    np.testing.assert_allclose(d.speed, [1.0, 1.0, 0.6, 0.2])
    assert d.slowed == 2 and "31 % of the skill's size" in d.reason
    assert "predicted sample 4 of 6" in d.reason


def test_gate_that_never_triggers_says_nothing():
    d = Gate().decide(np.full(10, 1e-4), size=0.1)
    assert not d.held and d.slowed == 0 and d.reason == ""


def test_gate_treats_nan_as_too_wide():
    d = Gate().decide(np.array([0.001, np.nan, 0.001]), size=0.1)
    assert d.executable == 1


@pytest.mark.parametrize("bad", [dict(level=1.0), dict(slow_fraction=0.5, max_fraction=0.2),
                                 dict(min_speed=0.0)])
def test_gate_rejects_bad_settings(bad):
    with pytest.raises(ValueError):
        Gate(**bad)


def test_skill_size_scales_with_the_alignment():
    demo = np.array([[0.0, 0.0], [0.06, 0.08]])
    assert skill_size(demo, 1.0) == pytest.approx(0.1)
    assert skill_size(demo, 2.5) == pytest.approx(0.25)


def test_retime_keeps_the_path_and_stretches_its_time():
    K = np.column_stack([np.linspace(0, 0.02, 11), np.zeros(11), np.zeros(11)])
    slow = retime(K, np.full(10, 0.5), 0.05)
    assert len(slow) == 21                                # twice the knots, same period
    np.testing.assert_allclose(slow[[0, -1]], K[[0, -1]])
    np.testing.assert_allclose(np.diff(slow[:, 0]), 0.001, atol=1e-12)
    assert retime(K, np.ones(10), 0.05) is not None and len(retime(K, np.ones(10), 0.05)) == 11


def test_slowed_continuation_draws_the_same_path_more_slowly(world):
    from p2a.sim.takeover.continuation import Continuation

    world.place([0.0, 0.0])
    K = np.column_stack([np.linspace(0, 0.03, 16), np.zeros(16), np.zeros(16)])
    sc = dict(sample_dt=0.05, ramp=0.1)
    times, inks = [], []
    for speed in (1.0, 0.4):
        world.place([0.0, 0.0])
        t0, n0 = world.t, len(world.ink.points("auto"))
        c = Continuation(K, "end", "", 16, check_path(world, K), None, np.full(15, speed))
        assert execute(world, c, sc) < 2.0
        times.append(world.t - t0)
        inks.append(world.ink.points("auto")[n0:])
    assert times[1] > times[0] + 0.8                      # 0.75 s at full speed, ~1.9 s slowed
    assert abs(inks[0][:, 0].max() - inks[1][:, 0].max()) < 1e-3
