"""Timing of the 1 kHz loop for the perf benchmark (``python -m experiments.perf``, item d)."""

from __future__ import annotations

import dataclasses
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
    """Wall time of one control step (model read-out + control law + torques + physics +
    ink) while holding a pose on the board, and of a bare physics step, in microseconds;
    ``real_time_factor`` = dt / control step. The two are timed in alternating blocks of
    ``steps`` steps, ``repeats`` of each, the bare steps in a second, identical world (so
    that the held arm is not let fall): this machine's speed drifts by up to 1.5× within a
    run, and alternating keeps both sides of ``ratio`` (control step ÷ physics step, the
    median of the per-block ratios) under the same conditions. Each time is a median over
    the blocks. ``control_law_us`` is the law with the gain matrix reused,
    ``control_law_rebuilt_us`` with it rebuilt every call, ``model_evaluations_per_step``
    how often the held arm's M and J were evaluated. One entry per controller backend; the
    top-level numbers are the first backend's (the default, torch).

    >>> r = control_step_timings(steps=50, repeats=1, backends=("torch",))
    >>> r["control_step_us"] > r["physics_step_us"] > 0 and r["ratio"] > 1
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
    bare = World(cfg)   # stepped without control: the arm falls there, not in ``world``
    try:
        world.place([0.0, 0.0])
        bare.place([0.0, 0.0])
        dt = world.dt
        m = world.robot.model()

        def control(n):
            world.hold(n * dt, phase="prompt")

        def law(n):
            for _ in range(n):
                world.ctrl.torque(m, m.p, world.R_d)

        def physics(n):
            for _ in range(n):
                bare.sim.step()

        # snapshots with M arrays of their own: each step rebuilds the gain matrix
        fresh = [dataclasses.replace(m, M=m.M.copy()) for _ in range(2)]

        def law_rebuilt(n):
            for i in range(n):
                world.ctrl.torque(fresh[i & 1], m.p, world.R_d)

        blocks = np.array([[_median_per_step(fn, steps, 1) for fn in (control, physics)]
                           for _ in range(repeats)])
        law_only = _median_per_step(law, steps, repeats)
        law_rebuilt_s = _median_per_step(law_rebuilt, steps, repeats)
        n0, e0 = world.steps, world.robot.model_evaluations
        control(steps)
        evaluated = (world.robot.model_evaluations - e0) / max(world.steps - n0, 1)
    finally:
        world.close()
        bare.close()
    control_s, bare_s = np.median(blocks, axis=0)
    return {"control_step_us": control_s * 1e6, "control_law_us": law_only * 1e6,
            "control_law_rebuilt_us": law_rebuilt_s * 1e6, "physics_step_us": bare_s * 1e6,
            "ratio": float(np.median(blocks[:, 0] / blocks[:, 1])),
            "model_evaluations_per_step": evaluated, "real_time_factor": dt / control_s}
