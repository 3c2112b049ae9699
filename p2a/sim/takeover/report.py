"""The result of a takeover scenario: its metrics (ink, coverage, tracking, timing) and the
honest verdict, plus what the picture needs."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from p2a.sim.physics.whiteboard import Ink, Whiteboard, distance_to_polyline
from p2a.sim.takeover.continuation import execute
from p2a.sim.takeover.outcome import Stop, ink_coverage, judge, takeover_index
from p2a.sim.takeover.stroke_ink import (
    stray_ink_mm,
    stroke_distances,
    stroke_metrics,
    takeover_stroke,
)
from p2a.sim.takeover.strokes import LIFT

__all__ = ["TakeoverResult", "finish", "reflex_stop", "reach_metrics", "gate_metrics",
           "prediction_metrics", "on_grid_ms", "base_metrics", "record_verdict", "execute_plan"]


@dataclass
class TakeoverResult:
    """Outcome of one scenario: ``metrics`` (JSON-ready) and the curves for the picture.

    ``metrics["outcome"]`` is ``completed``, ``held`` or ``aborted`` (see
    :mod:`p2a.sim.takeover.outcome`), ``metrics["reason"]`` one line saying why.
    """

    metrics: dict
    board: object
    ink: object
    demos: dict                 # name -> (T, 2) demonstration as placed on the board
    intended: np.ndarray        # (K, 2) the shape the operator was drawing
    prompt: np.ndarray          # (k, 2) measured prompt the prediction saw
    prediction: np.ndarray      # (H, 2) continuation sent to the arm (may be empty)
    takeover_at: np.ndarray | None
    message: str = ""
    extra: dict = field(default_factory=dict)   # "model": the fitted model, "trace": spatial

    @property
    def outcome(self) -> str:
        return self.metrics["outcome"]


def reflex_stop(world) -> Stop:
    """The stop of a run that a safety reflex ended."""
    r = world.reflex
    return Stop("aborted", f"torque saturated for {r['saturated_ms']:.0f} ms (joint {r['joint']}, "
                f"{r['torque_ratio']:.1f}x its limit) during {r['phase']}; the arm was stopped "
                "with damping")


def reach_metrics(cont) -> dict:
    """The reach check of a continuation, JSON-ready."""
    r = cont.reach
    return dict(kind=r.kind, feasible=r.feasible, total=r.total, checked=r.checked,
                max_residual_mm=r.max_residual_mm)


def gate_metrics(cont) -> dict:
    """What the tube gate did to a continuation, JSON-ready: ``gated_steps`` = predicted
    samples it slowed or cut off, ``gate_reason`` ("" when it did nothing)."""
    g = cont.gate
    if g is None:
        return dict(gated_steps=0, gate_slowed=0, gate_cut=0,
                    gate_reason=cont.reason if cont.stop == "gated" else "")
    cut = len(g.fraction) - g.executable
    return dict(gated_steps=cont.slowed + cut, gate_slowed=cont.slowed, gate_cut=cut,
                gate_reason=g.reason, tube_fraction_max=float(np.max(g.fraction)),
                tube_fraction_first=float(g.fraction[0]))


def on_grid_ms(world, seconds: float) -> float:
    """A sim-time span in ms, rounded to the world's step: sums of 1 ms steps drift by
    ulps, and a 50 ms latency must not read as 50.000000001 > 50."""
    return round(seconds / world.dt) * (world.dt * 1e3)


def execute_plan(world, plan, sc: dict, metrics: dict) -> tuple[Stop, str]:
    """Execute a committed takeover plan's continuation, every scenario alike: the takeover
    latency (firing or release → first autonomous motion), the samples executed, the reach
    check and the tracking error go into ``metrics``. Returns the stop to judge the run by
    and the stop reason (``"reflex"`` when a safety reflex ended it)."""
    cont = plan.continuation
    metrics.update(takeover_latency_ms=on_grid_ms(world, world.t - plan.t_fire),
                   executed_samples=cont.samples, reach=reach_metrics(cont))
    metrics["tracking_rms_mm"] = execute(world, cont, sc)
    if world.stopped:
        return reflex_stop(world), "reflex"
    return Stop("held" if cont.partial else "done", cont.reason), cont.stop


def prediction_metrics(plan) -> dict:
    """What the model said at the takeover, JSON-ready: its stop, length and timing, and what
    its tube was read from (the alignment misfit and the calibration)."""
    pred = plan.prediction
    out = dict(prediction_stop_reason=str(pred.stop_reason),
               prediction_samples=int(len(pred.positions)),
               predict_ms=plan.predict_ms, plan_ms=plan.plan_ms,
               head_samples=plan.head_samples, head_ms=plan.head_ms)
    if pred.tube_inputs is not None and pred.calibration is not None:
        out.update(alignment_misfit=float(pred.tube_inputs.misfit),
                   tube_calibration=pred.calibration.name)
    return out


def base_metrics(world, wall_total: float) -> dict:
    """The timing and torque numbers every scenario reports (None without a world)."""
    if world is None:
        return dict(real_time_factor=None, real_time_factor_total=None, step_us=None,
                    sim_time_s=0.0, wall_time_s=wall_total, max_torque_ratio=None,
                    saturated_steps=None, max_command_step_mm=None,
                    model_evaluations_per_step=None)
    sim_time = world.t
    return dict(
        # simulated time / wall time spent in the 1 kHz loop (control + physics + ink)
        real_time_factor=sim_time / max(world.wall, 1e-9),
        # the same over the whole job (GeoGP fit and prediction, world set-up included)
        real_time_factor_total=sim_time / max(wall_total, 1e-9),
        real_time_factor_cpu=sim_time / max(world.cpu, 1e-9),
        step_us=1e6 * world.wall / max(world.steps, 1),
        sim_time_s=sim_time, wall_time_s=wall_total,
        max_torque_ratio=world.ctrl.max_ratio, saturated_steps=world.ctrl.saturated_steps,
        max_command_step_mm=world.max_command_step * 1e3,
        # how often M and J were evaluated (p2a.sim.physics.panda.Panda: model_every, model_tolerance)
        model_evaluations_per_step=world.robot.model_evaluations / max(world.steps, 1),
    )


def run_in_world(setup, metrics: dict, load, body, frame_hook, what: str) -> TakeoverResult:
    """The frame both scenarios share: ``load(setup)`` -> (model, fit seconds), where a
    ``ValueError`` ends the run ``aborted`` naming ``what`` could not be loaded; then
    ``body(setup, world, model, metrics, wall0)`` in a fresh world, closed afterwards; the
    result's ``extra["model"]`` is the model."""
    from p2a.sim.physics.world import World

    wall0 = time.perf_counter()
    try:
        model, fit_s = load(setup)
    except ValueError as e:
        return finish(setup, None, metrics, Stop("aborted", f"could not load the {what}: {e}"),
                      "aborted", wall0)
    metrics["model_fit_s"] = fit_s
    world = World(setup.world, frame_hook=frame_hook)
    try:
        result = body(setup, world, model, metrics, wall0)
    finally:
        world.close()
    result.extra.setdefault("model", model)      # what p2a.sim.takeover.learn adds a rendition to
    return result


def record_verdict(metrics: dict, stop: Stop, goals, world):
    """Judge the run (:func:`~p2a.sim.takeover.outcome.judge`) and write the verdict into ``metrics``
    (with a reflex, if one fired, and the keys every scenario reports); returns it."""
    if world is not None and world.reflex is not None:
        metrics["reflex"] = dict(world.reflex)
    metrics.setdefault("takeover_latency_ms", None)
    metrics.setdefault("tracking_rms_mm", None)
    metrics.setdefault("gated_steps", 0)
    metrics.setdefault("gate_reason", "")
    verdict = judge(stop, metrics, goals)
    metrics.update(outcome=verdict.outcome, reason=verdict.reason,
                   goals_missed=list(verdict.missed), goals=goals.as_dict())
    return verdict


def finish(setup, world, metrics: dict, stop: Stop, stop_reason: str, wall0: float,
           prompt=None, prediction=None, takeover_at=None, progress: int = 0,
           travel=None) -> TakeoverResult:
    """Measure the ink, judge the run and pack the result.

    ``takeover_at`` (2,): where the arm took over (None: nobody did — the whole intended shape
    is the part to cover); ``progress``: the index of the intended shape the operator had
    reached, to find the takeover point on a shape that crosses itself. For a drawing of
    several strokes (``setup.drawing``) ``prompt`` is the measured prompt as a
    :class:`~p2a.drawing.Drawing`, the ink is judged stroke by stroke, and ``travel`` (M, 2)
    is the commanded pen-up travel (NaN rows between hops), kept for the picture in
    ``extra["travel"]``.
    """
    goals = setup.goals
    metrics.update(base_metrics(world, time.perf_counter() - wall0))
    if world is not None:
        board, ink = world.board, world.ink
    else:
        board = Whiteboard(None, **setup.world.board)
        ink = Ink(board)
    pts = ink.points("prompt", "auto")
    intended = setup.intended
    extra = {}
    if setup.drawing is not None:
        extra.update(prompt_drawing=prompt, intended_drawing=setup.drawing,
                     travel=np.zeros((0, 2)) if travel is None else travel)
        stop = _stroke_ink(setup, ink, metrics, stop, prompt, takeover_at, prediction)
        prompt = getattr(prompt, "points", prompt)
    else:
        start = 0 if takeover_at is None else takeover_index(intended, takeover_at, progress)
        metrics.update(
            ink_error_mm=float(distance_to_polyline(pts, intended).mean() * 1e3) if len(pts)
            else float("nan"),
            ink_coverage=ink_coverage(pts, intended[start:], goals.coverage_tolerance_mm * 1e-3),
            continuation_from=int(start))
    metrics.update(ink_points=int(len(pts)), stop_reason=stop_reason)
    verdict = record_verdict(metrics, stop, goals, world)
    empty = np.zeros((0, 2))
    return TakeoverResult(
        metrics=metrics, board=board, ink=ink, demos=dict(setup.demos), intended=intended,
        prompt=empty if prompt is None else np.asarray(prompt),
        prediction=empty if prediction is None else np.asarray(prediction),
        takeover_at=None if takeover_at is None else np.asarray(takeover_at, float),
        message=verdict.reason, extra=extra)


def _stroke_ink(setup, ink, metrics: dict, stop: Stop, prompt, takeover_at,
                prediction=None) -> Stop:
    """The ink of a takeover of several strokes into ``metrics``, stroke by stroke
    (:func:`~p2a.sim.takeover.stroke_ink.stroke_metrics`), with the stray ink of the robot's
    pen-up travel; ``prompt``: the measured prompt (a Drawing, or None). A run that stopped
    short gets the stroke it held in (the end of ``prediction``, the commanded pen-down
    path) and those it did not draw named in its reason."""
    drawing, goals = setup.drawing, setup.goals
    n_prompt = 0 if prompt is None or not len(prompt) else prompt.n_strokes
    k, j = takeover_stroke(drawing, n_prompt, takeover_at)
    m = stroke_metrics(ink.points("prompt", "auto"), drawing, (k, j),
                       goals.coverage_tolerance_mm * 1e-3)
    metrics.update(m, strokes=drawing.n_strokes, continuation_from=int(j),
                   continuation_from_stroke=k + 1, stray_ink_mm=stray_ink_mm(ink, LIFT),
                   prompt_strokes=n_prompt)
    if stop.kind != "held" or prediction is None or not np.isfinite(prediction).any():
        return stop
    end = np.asarray(prediction)[np.isfinite(prediction).all(axis=1)][-1]   # where it held
    last = int(np.argmin(stroke_distances(end[None], drawing)[0]))
    n = drawing.n_strokes
    rest = f", strokes {last + 2}–{n} not drawn" if last + 2 < n else (
        f", stroke {n} not drawn" if last + 1 < n else "")
    return Stop("held", f"{stop.reason}; held in stroke {last + 1} of {n}{rest}")
