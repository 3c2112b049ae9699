"""Timing of the 1 kHz loop for the perf benchmark (``python -m experiments.perf``, item d)."""

from __future__ import annotations

import time

import numpy as np

from .world import World, WorldConfig


def _median_per_step(fn, steps: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn(steps)
        times.append((time.perf_counter() - t) / steps)
    return float(np.median(times))


def control_step_timings(steps: int = 2000, repeats: int = 5,
                         backends=("torch", "numpy")) -> dict:
    """Median wall time of one control step (model read-out + control law + torques + physics
    + ink) while holding a pose on the board, and of a bare physics step, in microseconds;
    ``real_time_factor`` = dt / control step. One entry per controller backend; the top-level
    numbers are the first backend's (the default, torch).

    >>> r = control_step_timings(steps=50, repeats=1, backends=("torch",))
    >>> r["control_step_us"] > r["physics_step_us"] > 0
    True
    """
    out: dict = {"steps": steps, "repeats": repeats, "backends": {}}
    for backend in backends:
        out["backends"][backend] = _time_backend(backend, steps, repeats)
    out.update(out["backends"][backends[0]])
    return out


def _time_backend(backend: str, steps: int, repeats: int) -> dict:
    cfg = WorldConfig()
    cfg.controller = {**cfg.controller, "backend": backend}
    world = World(cfg)
    try:
        world.place([0.0, 0.0])
        dt = world.dt
        control = _median_per_step(lambda n: world.hold(n * dt, phase="prompt"), steps, repeats)
        m = world.robot.model()

        def law(n):
            for _ in range(n):
                world.ctrl.torque(m, m.p, world.R_d)

        def physics(n):
            for _ in range(n):
                world.sim.step()

        law_only = _median_per_step(law, steps, repeats)
        bare = _median_per_step(physics, steps, repeats)
    finally:
        world.close()
    return {"control_step_us": control * 1e6, "control_law_us": law_only * 1e6,
            "physics_step_us": bare * 1e6, "real_time_factor": dt / control}
