"""plan_takeover: when the arm may start, with and without starting on the head of the plan.

The computing time is read from a fake clock that the fake model advances, so what is charged
to the simulation is exact and no assertion depends on this machine's speed."""

from types import SimpleNamespace

import numpy as np
import pytest

from p2a.sim.takeover import continuation
from p2a.sim.takeover.continuation import plan_takeover

SC = dict(gate=dict(level=0.95, slow_fraction=0.15, max_fraction=0.3, min_speed=0.3),
          truncate=None, blend_samples=10, infeasible="prefix", head_samples=16, sample_dt=0.05)
PATH = np.column_stack([np.linspace(0.0, 0.08, 81)[1:], np.zeros(80)])   # 1 mm a sample


class Clock:
    def __init__(self):
        self.now = 0.0

    def perf_counter(self):
        return self.now


class FakePrediction:
    def __init__(self, positions):
        self.positions = positions
        self.transform = SimpleNamespace(scale=1.0)

    def tube(self, level):
        return np.zeros(len(self.positions))


class FakeModel:
    """``predict(prompt, max_steps)``: ``path``'s first samples; each call costs ``head_s``
    (with a cap) or ``whole_s`` (without) on the clock."""

    def __init__(self, clock, head_s=0.01, whole_s=0.2, whole_path=PATH):
        self.clock, self.head_s, self.whole_s, self.whole_path = clock, head_s, whole_s, whole_path
        self.calls = []

    def __call__(self, prompt, max_steps=None):
        self.calls.append(max_steps)
        if max_steps is None:
            self.clock.now += self.whole_s
            return FakePrediction(self.whole_path), self.whole_path, {}
        self.clock.now += self.head_s
        return FakePrediction(PATH[:max_steps]), PATH, {}


@pytest.fixture
def clock(monkeypatch):
    c = Clock()
    monkeypatch.setattr(continuation, "time", c)
    return c


def _plan(world, model, **sc):
    world.place([0.0, 0.0])
    return plan_takeover(world, model, np.zeros((5, 2)), dict(SC, **sc))


def test_arm_starts_on_the_checked_head_while_the_rest_is_planned(world, clock):
    model = FakeModel(clock)
    plan = _plan(world, model)
    assert model.calls == [16, None]
    assert plan.head_samples == 16 and plan.head_ms == pytest.approx(10.0)
    assert plan.commit_at - plan.t_fire == pytest.approx(0.010)      # the head's time only
    assert plan.predict_ms == pytest.approx(200.0)
    assert plan.continuation.samples == len(PATH)                     # the whole plan executes


def test_arm_waits_for_everything_when_the_plan_outlasts_drawing_the_head(world, clock):
    plan = _plan(world, FakeModel(clock, whole_s=0.9))               # 16 samples take 0.8 s
    assert plan.head_samples == 0
    assert plan.commit_at - plan.t_fire == pytest.approx(0.910)


def test_arm_waits_for_everything_when_the_plan_does_not_begin_with_the_head(world, clock):
    bent = PATH.copy()
    bent[5:, 1] += 1e-4                                # the whole prediction differs at sample 5
    plan = _plan(world, FakeModel(clock, whole_path=bent))
    assert plan.head_samples == 0
    assert plan.commit_at - plan.t_fire == pytest.approx(0.210)
    assert np.allclose(plan.continuation.knots[-1, :2], bent[-1])


def test_arm_waits_for_everything_when_the_head_outruns_the_plan(world, clock):
    plan = _plan(world, FakeModel(clock, whole_path=PATH[:8]))       # the whole plan is shorter
    assert plan.head_samples == 0 and plan.continuation.samples == 8


@pytest.mark.parametrize("sc", [dict(head_samples=0), dict(infeasible="refuse")])
def test_no_head_without_head_samples_or_when_a_bad_path_must_be_refused_whole(world, clock, sc):
    model = FakeModel(clock)
    plan = _plan(world, model, **sc)
    assert model.calls == [None] and plan.head_samples == 0 and plan.head_ms is None
    assert plan.commit_at - plan.t_fire == pytest.approx(0.200)
