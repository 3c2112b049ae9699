"""Timing of the 1 kHz loop for the perf benchmark (``python -m experiments.perf``, item d)."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from p2a.sim.physics.world import World, WorldConfig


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
    ink) and of a bare physics step, in microseconds; ``real_time_factor`` = dt / control
    step. The control step is timed holding a pose on the board (``control_step_us``, the
    issue's measure) and drawing a circle at 0.1 m/s (``drawing_step_us``), in blocks of
    ``steps`` steps that alternate with blocks of bare physics steps, ``repeats`` of each;
    the bare steps run in a second, identical world (so that the arm is not let fall).
    This machine's speed drifts by up to 1.5× within a run; alternating keeps both sides
    of ``ratio`` (control step ÷ physics step, the median of the per-block ratios) under
    the same conditions. Each time is a median over the blocks. ``control_law_us`` is the
    law with the gain matrix reused, ``control_law_rebuilt_us`` with it rebuilt every
    call; ``model_evaluations_per_step`` (``drawing_…``) says how often M and J were
    evaluated. One entry per controller backend; the top-level numbers are the first
    backend's (the default, torch).

    >>> r = control_step_timings(steps=50, repeats=1, backends=("torch",))
    >>> r["control_step_us"] > r["physics_step_us"] > 0 and r["ratio"] > 1
    True
    """
    out: dict = {"steps": steps, "repeats": repeats, "backends": {}}
    for backend in backends:
        out["backends"][backend] = _time_backend(backend, steps, repeats)
    out.update(out["backends"][backends[0]])
    return out


class _Circle:
    """A 4 cm circle through the pen's start at 0.1 m/s, after a 0.5 s ramp from rest
    (constant angular acceleration), sampled once and stepped through as
    :meth:`World.follow` does (world-frame targets computed beforehand)."""

    def __init__(self, world, radius: float = 0.04, speed: float = 0.1, ramp: float = 0.5,
                 duration: float = 60.0):
        self.world, self.ramp = world, ramp
        w = speed / radius
        t = np.arange(int(round(duration / world.dt))) * world.dt
        th = np.where(t < ramp, 0.5 * w / ramp * t * t, w * (t - 0.5 * ramp))
        thd = np.where(t < ramp, w * t / ramp, w)
        thdd = np.where(t < ramp, w / ramp, 0.0)
        c, s, z = np.cos(th), np.sin(th), np.zeros_like(t)
        P = world.desired + radius * np.column_stack([c - 1.0, s, z])
        V = radius * np.column_stack([-s * thd, c * thd, z])
        A = radius * np.column_stack([-(c * thd ** 2 + s * thdd), c * thdd - s * thd ** 2, z])
        b = world.board
        self.P, self.Pw, self.Vw, self.Aw = P, b.centre + P @ b.R.T, V @ b.R.T, A @ b.R.T
        self.k = 0

    def run(self, n: int) -> None:
        w, P, Pw, Vw, Aw = self.world, self.P, self.Pw, self.Vw, self.Aw
        for k in range(self.k, self.k + n):
            w.step(P[k], phase="prompt", world_targets=(Pw[k], Vw[k], Aw[k]))
        self.k += n


def _alternating(fn, physics, steps: int, repeats: int) -> np.ndarray:
    """(repeats, 2) seconds per step of ``fn`` and ``physics``, timed in alternate blocks."""
    return np.array([[_median_per_step(f, steps, 1) for f in (fn, physics)]
                     for _ in range(repeats)])


def _evaluations_per_step(world, fn, steps: int) -> float:
    n0, e0 = world.steps, world.robot.model_evaluations
    fn(steps)
    return (world.robot.model_evaluations - e0) / max(world.steps - n0, 1)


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

        held = _alternating(control, physics, steps, repeats)
        law_only = _median_per_step(law, steps, repeats)
        law_rebuilt_s = _median_per_step(law_rebuilt, steps, repeats)
        held_evaluated = _evaluations_per_step(world, control, steps)
        ramp = 0.5   # s from rest to speed, untimed; then the timed blocks and one more
        circle = _Circle(world, ramp=ramp, duration=ramp + (repeats + 2) * steps * dt)
        circle.run(int(round(ramp / dt)))
        drawing = _alternating(circle.run, physics, steps, repeats)
        drawing_evaluated = _evaluations_per_step(world, circle.run, steps)
        stopped = world.stopped
    finally:
        world.close()
        bare.close()
    if stopped:   # a safety stop would time the cheap braking law instead
        raise RuntimeError("the timed arm stopped on a safety reflex: the timings are not valid")
    control_s, bare_s = np.median(held, axis=0)
    return {"control_step_us": control_s * 1e6, "control_law_us": law_only * 1e6,
            "control_law_rebuilt_us": law_rebuilt_s * 1e6, "physics_step_us": bare_s * 1e6,
            "ratio": float(np.median(held[:, 0] / held[:, 1])),
            "model_evaluations_per_step": held_evaluated,
            "drawing_step_us": float(np.median(drawing[:, 0])) * 1e6,
            "drawing_ratio": float(np.median(drawing[:, 0] / drawing[:, 1])),
            "drawing_model_evaluations_per_step": drawing_evaluated,
            "real_time_factor": dt / control_s}
