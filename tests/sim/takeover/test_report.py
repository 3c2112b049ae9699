from types import SimpleNamespace

from p2a.sim.takeover.outcome import Goals
from p2a.sim.takeover.report import on_grid_ms


def test_a_latency_of_fifty_steps_meets_a_fifty_ms_goal():
    world = SimpleNamespace(dt=0.001)
    t = 0.0
    for _ in range(29_000):          # 29 s of 1 kHz steps: the sum has drifted by ulps
        t += world.dt
    t_fire = t
    for _ in range(50):
        t += world.dt
    assert (t - t_fire) * 1e3 != 50.0              # the raw difference is off the grid
    latency = on_grid_ms(world, t - t_fire)
    assert latency == 50.0
    assert Goals(takeover_latency_ms=50.0).missed({"takeover_latency_ms": latency}) == []
    assert Goals(takeover_latency_ms=50.0).missed({"takeover_latency_ms": on_grid_ms(world, 0.051)})
