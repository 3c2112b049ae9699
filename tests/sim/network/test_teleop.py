"""Channel, watchdog, operators and release detection."""

import numpy as np
import pytest

from p2a.sim.network.link import Packet, simulate_link
from p2a.sim.network.teleop import Channel, HandDrag, ReleaseDetector, TeleOperator, Watchdog


def test_channel_delays_drops_and_cuts():
    ch = Channel(latency=0.05, loss=0.3, cut_time=1.0, seed=1)
    for k in range(40):
        ch.send(k * 0.05, [0.0, 0.0])
    got = ch.receive(10.0)
    assert all(p.sent < 1.0 for p in got)
    assert all(abs(p.arrival - p.sent - 0.05) < 1e-12 for p in got)
    assert 0 < ch.dropped < 40 and ch.sent == 40
    assert len(got) < 20


def test_channel_rejects_bad_settings():
    with pytest.raises(ValueError):
        Channel(loss=1.0)
    with pytest.raises(ValueError):
        Watchdog(timeout=0.0)


@pytest.mark.parametrize("adaptive", [False, True])
@pytest.mark.parametrize("timeout, loss", [(0.1, 0.0), (0.25, 0.1)])
def test_watchdog_fires_within_timeout_after_cut(timeout, loss, adaptive):
    dt, cut = 1e-3, 0.7
    ch = Channel(latency=0.04, jitter=0.01, loss=loss, cut_time=cut, seed=0)
    dog = Watchdog(timeout, adaptive=adaptive)
    dog.arm(0.0)
    last_arrival = None
    for k in range(3000):
        t = k * dt
        if k % 50 == 0:
            ch.send(t, [0.0, 0.0])
        for pkt in ch.receive(t):
            dog.feed(t, pkt.seq, pkt.sent)
            last_arrival = t
        if dog.check(t):
            break
    assert dog.fired_at is not None
    assert dog.fired_at > cut
    assert dog.fired_at - last_arrival <= dog.timeout_at_fire + dt + 1e-9
    # no false alarm before the cut despite losses
    assert dog.fired_at >= last_arrival + dog.timeout_at_fire
    assert dog.timeout_at_fire >= timeout           # the configured value is the floor
    if not adaptive:
        assert dog.timeout_at_fire == timeout
    assert dog.false_alarms == 0 and len(dog.events) == 1


def test_watchdog_is_armed_from_the_start():
    """A link that never delivers is noticed after the connect timeout (nothing to feed it)."""
    dog = Watchdog(0.2, connect_timeout=0.5)
    dog.arm(1.0)
    assert not dog.check(1.4)
    assert dog.check(1.51) and dog.fired_at == pytest.approx(1.51)


def test_watchdog_learns_a_longer_timeout_on_a_jittery_lossy_link():
    ch = Channel(latency=0.05, jitter=0.1, loss=0.05, seed=3)
    dog = Watchdog(0.2)
    dog.arm(0.0)
    for k in range(200):
        ch.send(k * 0.05, [0.0, 0.0])
    for pkt in ch.receive(20.0):
        dog.feed(pkt.arrival, pkt.seq, pkt.sent)
    # four lost packets in a row (p^4 ~ 6e-6) plus the delay spread
    assert 0.28 < dog.timeout < 0.45


def test_watchdog_recovers_when_packets_return():
    dog = Watchdog(0.2, adaptive=False)
    dog.arm(0.0)
    dog.feed(0.05)
    assert dog.check(0.3)
    dog.recover(0.32)
    dog.feed(0.32)
    assert not dog.check(0.4) and dog.fired_at is None
    assert dog.false_alarms == 1 and dog.events[0]["recovered_at"] == pytest.approx(0.32)
    dog.disarm()
    assert not dog.check(5.0)


def test_channel_marks_corrupt_packets_invalid_without_changing_losses():
    clean = Channel(loss=0.2, seed=4)
    dirty = Channel(loss=0.2, seed=4, corrupt=0.5)
    for ch in (clean, dirty):
        for k in range(100):
            ch.send(k * 0.05, [0.1, 0.0])
    a, b = clean.receive(10.0), dirty.receive(10.0)
    assert [p.seq for p in a] == [p.seq for p in b]
    assert all(p.valid for p in a)
    assert 20 < sum(not p.valid for p in b) < 80
    assert Packet(0.0, 0, 0.0, np.zeros(2), done=True).valid


def test_link_only_false_alarms_are_rare_at_5_percent_loss():
    """The goal's condition (5 % loss, 0.1 s jitter), fewer seeds than the faults app's 200."""
    runs = [simulate_link(7.0, 7.0, channel=dict(latency=0.05, jitter=0.1, loss=0.05, seed=s))
            for s in range(40)]
    assert sum(r.false_alarms > 0 for r in runs) == 0
    assert all(r.takeover_true and r.detection_delay < 0.6 for r in runs)


def test_link_only_recovers_a_false_alarm_before_commit():
    # a link that drops 40 % with a short fixed timeout fires while up; packets come back
    r = simulate_link(5.0, None, channel=dict(latency=0.05, loss=0.4, seed=1),
                      watchdog=dict(timeout=0.06, adaptive=False), commit_delay=0.5)
    assert r.false_alarms > 0 and r.recovered == r.false_alarms
    assert r.fired_at is None and not r.takeover_true


def test_teleoperator_chord_velocity_reaches_the_samples():
    path = np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.02]])
    op = TeleOperator(path, dt=0.05, gain=10.0, feedback=0.0)
    nu = op.command(0.05, path[1])
    np.testing.assert_allclose(path[1] + 10.0 * nu * 0.05, path[2])


def test_teleoperator_on_the_sample_grid_does_not_depend_on_clock_rounding():
    """A time a few ulps below sample 1 (a clock summed from 1 ms steps) still means sample 1:
    the chord velocity towards sample 2, not the one that ended there."""
    path = np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.02]])
    op = TeleOperator(path, dt=0.05, gain=10.0, feedback=0.0)
    clock = sum([0.001] * 50)                       # 0.05000000000000003
    for t in (np.nextafter(0.05, 0.0), 0.05, clock):
        p, v = op.reference(t)
        np.testing.assert_allclose(v, (path[2] - path[1]) / 0.05)
        np.testing.assert_allclose(p, path[1], atol=1e-12)


def test_operator_sees_the_pen_one_latency_ago_whatever_the_clock_rounding():
    """The video frame compared with the plan is the one sent one latency earlier, even when
    the clock's sums of 1 ms steps land a few ulps either side of the 50 ms grid."""
    from p2a.sim.network.teleop import RemoteLink

    path = np.column_stack([np.linspace(0.0, 0.1, 101), np.zeros(101)])
    for t0 in (0.3, 22.402, 1234.5):
        op = TeleOperator(path, dt=0.05, gain=1.0, feedback=1.0)
        ch = Channel(latency=0.05, jitter=0.0, loss=0.0)
        link = RemoteLink(op, ch, Watchdog(), t0, 0.1)
        t = t0
        for k in range(200):
            if k % 50 == 0:
                # the pen is exactly where the operator meant it, so no feedback is needed
                link.send(t, op.reference(max(t - t0 - 0.05, 0.0))[0])
            t += 0.001
        sent = [p.nu for p in ch.receive(t + 1.0)]
        np.testing.assert_allclose(np.array(sent), 0.001 / 0.05 * np.array([[1.0, 0.0]] * 4),
                                   atol=1e-12)


def test_hand_drag_lets_go():
    hand = HandDrag([[0.0, 0.0], [0.02, 0.0]], dt=0.05, release_time=0.03, max_force=5.0)
    f = hand.force(0.01, [0.0, 0.0], [0.0, 0.0])
    assert 0 < np.linalg.norm(f) <= 5.0 + 1e-12
    assert np.all(hand.force(0.04, [0.0, 0.0], [0.0, 0.0]) == 0)


def test_release_is_detected_in_simulation(world):
    world.place([0.0, 0.0])
    world.set_compliant(True)
    path = np.column_stack([np.linspace(0, 0.03, 21), np.zeros(21)])
    hand = HandDrag(path, dt=0.05, release_time=0.6)
    det = ReleaseDetector(dt=world.dt)
    axes = world.board.R[:, :2]
    t0 = world.t
    held_by = None
    for _ in range(1200):
        pen = world.pen_board()
        m = world.last_model
        v = axes.T @ (m.J[:3] @ m.dq)
        f = hand.force(world.t - t0, pen[:2], v)
        m = world.step(np.array([pen[0], pen[1], 0.0]), push_uv=f, phase="prompt")
        if det.held and held_by is None:
            held_by = world.t - t0
        if det.update(world.t, m.M, m.J, m.h, m.dq, world.last_tau, axes):
            break
    assert held_by is not None and held_by < 0.3
    assert det.released_at is not None
    delay = det.released_at - (t0 + 0.6)
    assert 0.0 <= delay < 0.1
    assert world.pen_board()[0] > 0.01          # the hand really moved the compliant arm
    assert abs(world.pen_board()[2]) < 1e-3     # while the pen stayed on the board


def test_the_watchdog_defaults_are_the_scenario_settings():
    """The watchdog's defaults are written once: the scenarios' WatchdogSettings."""
    import inspect
    from dataclasses import asdict

    from p2a.sim.takeover.settings import WatchdogSettings

    sig = inspect.signature(Watchdog.__init__).parameters
    assert {k: sig[k].default for k in asdict(WatchdogSettings())} == asdict(WatchdogSettings())
