"""Spatial takeover: the Panda learns a 3-D skill and completes a moved copy of it in space.

The skill is a space curve (:mod:`p2a.datasets.space_corpus`) placed in the free space above the board
(board frame: u, v in the board's plane, h up from it). The arm is guided along it once and
the pen path it measures is the demonstration GeoGP learns (T, 3). A remote operator then
streams velocities (over the same lossy channel as the passive scenario) to draw a copy that
is moved, turned about the board's normal, tilted out of its plane and scaled; the link is cut
part-way, the watchdog notices, GeoGP completes the copy in 3-D from the measured pen path,
the tube gate and the reach check vet the continuation, and the arm follows it. The pen leaves
no ink in the air: its path is recorded as a *trace*, and the trace is what is judged.

The impedance law is the full 6-D one of :class:`~p2a.sim.physics.controller.TaskSpaceImpedance`:
position in all three axes, and the pen's orientation *held* (perpendicular to the board,
as when drawing), because a space curve defines no tool orientation of its own.

Reported in ``metrics``: ``path_error_mm`` (mean distance of the autonomous trace to the
intended continuation), ``path_coverage`` (share of the intended continuation the trace passes
within ``coverage_tolerance_mm``), ``tracking_rms_mm``, ``takeover_latency_ms``,
``real_time_factor``; the outcome is ``completed`` only if the whole continuation ran and no
goal was missed (:func:`~p2a.sim.takeover.outcome.judge`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from p2a.geometry.similarity import Similarity
from p2a.sim.network.remote import teleoperate
from p2a.sim.physics.reference import PathReference
from p2a.sim.physics.whiteboard import distance_to_polyline
from p2a.sim.scenarios.base import Scenario, register
from p2a.sim.takeover.outcome import Stop, ink_coverage, takeover_index
from p2a.sim.takeover.report import (
    TakeoverResult,
    base_metrics,
    execute_plan,
    gate_metrics,
    prediction_metrics,
    record_verdict,
    reflex_stop,
)
from p2a.sim.takeover.settings import (
    POSITIVE,
    LinkedSettings,
    SettingError,
    SpatialIntended,
    nested,
    setting,
    space_shape,
    text,
    vector,
)
from p2a.sim.takeover.setup import AIR_CLEARANCE, on_board

__all__ = ["SpatialSettings", "Spatial", "SPATIAL", "run_spatial"]


@dataclass
class SpatialSettings(LinkedSettings):
    """The spatial takeover's settings and their defaults (``scenario=spatial``): the space
    curve ``shape`` scaled so that its bounding box's longest side is ``size`` (m), its box
    centre at ``demo_at`` (board frame u, v, h); the operator's copy ``intended`` is scaled,
    turned by ``angle_deg`` about the board normal and tilted by ``tilt_deg`` about the
    board's u axis, its centre moved to ``intended.at``.

    >>> SpatialSettings().intended.at, hasattr(SpatialSettings(), "checkpoint")
    ([0.12, 0.0, 0.1], False)
    """

    name: str = setting("spatial", text)
    shape: str = setting("viviani", space_shape)
    size: float = setting(0.12, POSITIVE)
    demo_at: list[float] = setting([-0.12, 0.0, 0.1], vector(3))
    intended: SpatialIntended = nested(SpatialIntended)


class Spatial(Scenario):
    """A 3-D skill learned by guiding the arm, completed in the air (the module docstring)."""

    name, schema = "spatial", SpatialSettings
    summary = "a 3-D skill drawn in the air above the board"

    def place(self, sc, board):
        return _spatial_shapes(sc, board)

    def run(self, setup, frame_hook=None) -> TakeoverResult:
        return _run_spatial(setup, frame_hook)

    def picture(self, path, result):
        """Draw ``result`` in 3-D to ``path`` (PNG)."""
        from p2a.sim.physics.render import spatial_png

        return spatial_png(path, result)


def _spatial_shapes(sc: dict, board) -> tuple[dict, np.ndarray, str]:
    """The spatial skill (T, 3) in the board frame (u, v, h) — the space curve scaled so its
    bounding box's longest side is ``size`` and its box centre put at ``demo_at`` — and the
    operator's copy, scaled, turned by ``angle_deg`` about the board normal and tilted by
    ``tilt_deg`` about the board's u axis about its centre, which goes to ``intended.at``."""
    from scipy.spatial.transform import Rotation

    from p2a.datasets.space_corpus import get_space_shape

    pts = get_space_shape(sc["shape"]).points
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    demo = Similarity.about((lo + hi) / 2, sc["size"] / float((hi - lo).max()), np.eye(3),
                            sc["demo_at"]).apply(pts)
    it = sc["intended"]
    turn = Rotation.from_euler("zx", [it["angle_deg"], it["tilt_deg"]], degrees=True).as_matrix()
    intended = Similarity.about(np.asarray(sc["demo_at"], float), it["scale"], turn,
                                it["at"]).apply(demo)
    for key, value, what, path in (("scenario.demo_at", sc["demo_at"], "the demonstration", demo),
                                   ("scenario.intended", it, "the intended copy", intended)):
        if path[:, 2].min() < AIR_CLEARANCE:
            raise SettingError(key, value, f"brings {what} within {AIR_CLEARANCE * 100:g} cm of "
                               f"the board (lowest h = {path[:, 2].min():.3f} m)")
        on_board(board, path[:, :2], key, value, what)
    return {"demo": demo}, intended, "demo"


class _Trace:
    """A frame hook that records the pen tip (board frame) while ``on``, and passes every
    frame on to ``then`` (the video)."""

    def __init__(self, then=None):
        self.then, self.on, self.points = then, False, []

    def __call__(self, world) -> None:
        if self.on:
            self.points.append(world.pen_board())
        if self.then is not None:
            self.then(world)

    def array(self) -> np.ndarray:
        return np.array(self.points) if self.points else np.zeros((0, 3))


SPATIAL = register(Spatial())


def run_spatial(scenario=None, sim=None, model=None, frame_hook=None,
                goals=None) -> TakeoverResult:
    """Learn a 3-D skill by guiding the arm, lose the teleoperation of a moved copy, complete it
    in 3-D. See the module docstring; settings :class:`SpatialSettings`.

    Example:
        >>> r = run_spatial({"truncate": 5})                                   # doctest: +SKIP
        >>> r.metrics["outcome"], r.metrics["stop_reason"]                      # doctest: +SKIP
        ('held', 'truncated')
    """
    return SPATIAL(scenario, sim, model, frame_hook, goals)


def _run_spatial(setup, frame_hook) -> TakeoverResult:
    """Guide the arm along the demonstration, fit the prepared model on what it measured,
    teleoperate the copy, take over."""
    from p2a.sim.physics.world import World

    sc = setup.scenario
    wall0 = time.perf_counter()
    trace = _Trace(frame_hook)
    metrics: dict = dict(scenario="spatial", shape=sc["shape"])
    world = World(setup.world, frame_hook=trace)
    try:
        learned = _guide_demo(world, setup.demos["demo"], sc)
        metrics["demo_samples"] = len(learned)
        if world.stopped:
            return _finish(setup, world, metrics, reflex_stop(world), "reflex", wall0, trace)
        t = time.perf_counter()
        gp = setup.model.fit(learned)
        metrics["model_fit_s"] = time.perf_counter() - t
        setup.demos["learned"] = learned
        result = _teleoperate_and_take_over(setup, world, gp, metrics, wall0, trace)
        result.extra["model"] = gp
        return result
    finally:
        world.close()


def _line(a: np.ndarray, b: np.ndarray, step: float = 0.005) -> np.ndarray:
    n = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1) + 1
    return a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)


def _guide_demo(world, demo: np.ndarray, sc: dict) -> np.ndarray:
    """Guide the arm along ``demo`` (T, 3) (board frame) at the sampling pace and return the
    pen path it measured, one sample per ``sample_dt``: what the skill learns."""
    world.place(demo[0][:2], height=float(demo[0][2]))
    ref = PathReference(demo, dt=sc["sample_dt"], ramp=sc["ramp"], t0=world.t)
    tick = max(int(round(sc["sample_dt"] / world.dt)), 1)
    n = int(round((ref.end_time - world.t) / world.dt)) + 1
    times = world.t + world.dt * np.arange(max(n, 0))
    P, V, A = ref.sample(times)
    measured = []
    for k in range(len(times)):
        world.step(P[k], V[k], A[k], phase="demo")
        if k % tick == 0:
            measured.append(world.board.to_board(world.robot.measured_pen_position()))
        if world.stopped:
            break
    world.hold(world.cfg.settle, "demo")
    return np.array(measured)


def _teleoperate_and_take_over(setup, world, gp, metrics, wall0, trace) -> TakeoverResult:
    sc, intended = setup.scenario, setup.intended
    world.follow(PathReference(_line(world.desired.copy(), intended[0]), dt=0.02,
                               ramp=sc["ramp"], t0=world.t), "travel")
    if world.stopped:
        return _finish(setup, world, metrics, reflex_stop(world), "reflex", wall0, trace)

    def predict(p, max_steps=None):
        pred = gp.predict(p, max_steps)
        return pred, gp.demo, dict(scale=float(pred.transform.scale))

    tele = teleoperate(world, sc, intended, predict, sample=_sample_in_air, move=_move_in_air)
    prompt_arr, plan, cut, link, ch = tele.prompt, tele.plan, tele.cut, tele.link, tele.channel
    committed = tele.committed
    metrics.update(cut_time_s=cut, prompt_samples=len(prompt_arr), packets_sent=ch.sent,
                   packets_dropped=ch.dropped)
    progress, finished = link.progress, link.finished
    if world.stopped:
        return _finish(setup, world, metrics, reflex_stop(world), "reflex", wall0, trace,
                       prompt_arr)
    if finished:
        return _finish(setup, world, metrics, Stop("done", "the operator finished the skill; "
                                                   "no takeover needed"), "operator finished",
                       wall0, trace, prompt_arr)
    if plan is None:
        return _finish(setup, world, metrics, Stop("held", "run ended without a decision"),
                       "hold: undecided", wall0, trace, prompt_arr)
    if plan.prediction is not None:
        metrics.update(**prediction_metrics(plan), **gate_metrics(plan.continuation))
    if not committed:
        stop_reason = plan.continuation.stop if plan.continuation else "hold: no skill"
        return _finish(setup, world, metrics, Stop("held", f"link lost: {plan.reason}"),
                       stop_reason, wall0, trace, prompt_arr)
    cont = plan.continuation
    metrics["takeover_true"] = cut is not None and plan.t_fire >= cut
    start = takeover_index(intended, cont.knots[0], progress)
    trace.on = True
    stop, stop_reason = execute_plan(world, plan, sc, metrics)
    trace.on = False
    return _finish(setup, world, metrics, stop, stop_reason, wall0, trace, prompt_arr, cont.knots,
                   start)


def _sample_in_air(world, link, k, t, tick):
    """The measured pen (u, v, h) at every sample tick of a live link."""
    if link.live(t) and k % tick == 0:
        return world.board.to_board(world.robot.measured_pen_position())
    return None


def _move_in_air(world, p_d, nu):
    """The pen in the air moved by the command ``nu`` (3,); nothing holds it back."""
    return p_d + nu * world.dt, nu, False


def _finish(setup, world, metrics, stop: Stop, stop_reason: str, wall0: float, trace,
            prompt=None, prediction=None, start: int | None = None) -> TakeoverResult:
    """Measure the trace against the intended continuation, judge the run, pack the result."""
    goals, intended = setup.goals, setup.intended
    metrics.update(base_metrics(world, time.perf_counter() - wall0))
    path = trace.array()
    rest = intended[start:] if start is not None else intended
    metrics.update(
        path_error_mm=float(distance_to_polyline(path, rest).mean() * 1e3) if len(path)
        else float("nan"),
        path_coverage=ink_coverage(path, rest, goals.coverage_tolerance_mm * 1e-3),
        trace_points=int(len(path)), stop_reason=stop_reason,
        continuation_from=None if start is None else int(start))
    verdict = record_verdict(metrics, stop, goals, world)
    empty = np.zeros((0, 3))
    return TakeoverResult(metrics, world.board, world.ink, setup.demos, intended,
                          empty if prompt is None else prompt,
                          empty if prediction is None else prediction[1:],
                          None if prediction is None else prediction[0], verdict.reason,
                          extra={"trace": path})
