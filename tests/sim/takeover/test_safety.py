"""Safety before and during motion: the reach check and the saturation reflex."""

import numpy as np
import pytest

from p2a.sim import PANDA_TORQUE_LIMITS
from p2a.sim.physics.world import World
from p2a.sim.takeover.reach import check_path


def test_reach_accepts_a_small_circle(world):
    world.place([0.0, 0.0])
    th = np.linspace(0, 2 * np.pi, 60)
    r = check_path(world, np.column_stack([0.03 * np.cos(th), 0.03 * np.sin(th)]))
    assert r.ok and r.feasible == r.total == 60 and r.max_residual_mm < 0.01


def test_reach_cuts_a_path_at_the_board_edge(world):
    world.place([0.0, 0.0])
    u = np.linspace(0.0, 0.4, 41)                # drawable |u| <= 0.28
    r = check_path(world, np.column_stack([u, np.zeros_like(u)]))
    assert r.kind == "off_board" and r.feasible == 29
    assert "leaves the board at knot 29 of 41" in r.reason


def test_reach_finds_where_the_arm_cannot_follow():
    with World(dict(board=dict(size=[0.8, 1.0]))) as w:      # the board reaches past the arm
        w.place([0.0, 0.0])
        v = np.linspace(0.0, -0.45, 46)                      # towards world x = 0.95 m
        path = np.column_stack([np.zeros_like(v), v])
        stretched = check_path(w, path)
        beyond = check_path(w, path, min_singular=0.0)
    # first the arm nears full stretch (torques blow up there), then it cannot reach at all
    assert stretched.kind == "singular" and "singularity" in stretched.reason
    assert beyond.kind == "unreachable" and "IK residual" in beyond.reason
    assert 10 < stretched.feasible < beyond.feasible < 46
    assert beyond.max_residual_mm < 1.0        # the feasible prefix is reached exactly


def test_reach_reports_joint_limits(world):
    world.place([0.0, 0.0])
    r = check_path(world, [[0.0, 0.0], [0.01, 0.0]], joint_margin=3.5)   # no joint can keep that
    assert r.kind == "joint_limit" and r.feasible == 0 and "to its limit" in r.reason


def test_sustained_saturation_stops_the_arm_with_damping(world):
    world.place([0.0, 0.0])
    far = np.array([0.25, 0.15, 0.2])                        # a jump no joint torque can make
    sent = []
    for _ in range(600):
        world.step(far, phase="auto")
        sent.append(world.last_tau)
    assert world.stopped
    r = world.reflex
    assert 20.0 < r["saturated_ms"] <= 22.0 and r["phase"] == "auto" and r["torque_ratio"] > 1
    assert np.all(np.abs(sent) <= PANDA_TORQUE_LIMITS + 1e-9)
    _, dq = world.robot.state()
    assert np.abs(dq).max() < 0.05                           # at rest after the braking
    q_before = world.robot.state()[0]
    world.hold(0.2, "auto")                                  # and it stays put
    assert np.abs(world.robot.state()[0] - q_before).max() < 1e-3


def test_brief_saturation_is_not_a_reflex(world):
    world.place([0.0, 0.0])
    target = world.desired + [0.08, 0.0, 0.0]                # an 8 cm step saturates a few ms
    for _ in range(300):
        world.step(target)
    assert 0 < world.ctrl.saturated_steps < 20 and not world.stopped


@pytest.mark.parametrize("ms", [5.0])
def test_reflex_threshold_is_configurable(ms):
    with World(dict(safety=dict(saturation_ms=ms, stop_time=0.05))) as w:
        w.place([0.0, 0.0])
        for _ in range(50):
            w.step([0.25, 0.15, 0.2])
        assert w.stopped and w.reflex["saturated_ms"] <= ms + 1.01
