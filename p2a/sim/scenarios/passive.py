"""Passive takeover (paper §IV-B): teleoperation is lost, GeoGP completes the skill.

An operator streams velocities over a lossy, delayed channel that may be cut; a watchdog,
armed from the start, notices the silence; GeoGP predicts the rest from the measured pen
path; the continuation is checked against the board and the arm; the arm executes what it
can. If packets come back before the arm has started, control returns to the operator and the
firing is logged as a false alarm.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from p2a.sim.network.remote import Teleoperation, teleoperate
from p2a.sim.physics.reference import PathReference
from p2a.sim.scenarios.base import Scenario, register
from p2a.sim.takeover.outcome import Stop
from p2a.sim.takeover.report import (
    TakeoverResult,
    execute_plan,
    finish,
    gate_metrics,
    prediction_metrics,
    reflex_stop,
    run_in_world,
)
from p2a.sim.takeover.settings import (
    POSITIVE,
    VEC2,
    LinkedSettings,
    OnBoardSettings,
    SettingError,
    demo_name,
    setting,
    text,
)
from p2a.sim.takeover.setup import board_drawing, on_board, similarity
from p2a.sim.takeover.strokes import StrokeRecorder, down_fraction_index, stroke_path

__all__ = ["PassiveSettings", "Passive", "PASSIVE", "run_passive"]


@dataclass
class PassiveSettings(OnBoardSettings, LinkedSettings):
    """The passive takeover's settings and their defaults (``scenario=passive``; any can be
    overridden, ``scenario.channel.loss=0.1``): the ``demo`` (a bundled demo, a word of the
    compound corpus, or a person's own .csv / .npy / .pt file,
    :func:`~p2a.sim.takeover.setup.board_demo`) placed with its centroid
    at ``demo_at`` (u, v), drawn first when ``draw_demo``; the operator draws ``intended``, a
    moved / rotated / scaled copy, over the lossy channel, which is cut after ``cut_fraction``
    of the drawing time; ``done_time``: s the operator sends "finished" messages after the
    last command.

    >>> PassiveSettings().channel.loss, PassiveSettings().watchdog.timeout
    (0.05, 0.2)
    """

    name: str = setting("passive", text)
    demo: str = setting("treble_clef", demo_name)
    demo_at: list[float] = setting([-0.13, 0.0], VEC2)
    done_time: float = setting(0.25, POSITIVE)


class Passive(Scenario):
    """Teleoperation lost → GeoGP completes the skill (the module docstring)."""

    name, schema = "passive", PassiveSettings
    summary = "teleoperation is lost mid-skill; the watchdog fires and the arm completes it"

    def place(self, sc, board):
        try:
            drawn = board_drawing(sc["demo"], sc["sample_dt"])
        except ValueError as exc:   # a person's file that the takeover cannot draw: one line
            raise SettingError("scenario.demo", sc["demo"],
                               str(exc).removeprefix(f"{sc['demo']}: ")) from None
        demo = similarity(drawn, at=sc["demo_at"])
        if sc["draw_demo"]:
            on_board(board, _points(demo), "scenario.demo_at", sc["demo_at"], "the demonstration")
        intended = similarity(demo, **sc["intended"])
        on_board(board, _points(intended)[:1], "scenario.intended.at", sc["intended"]["at"],
                 "the intended shape's start")
        return {"demo": demo}, intended, "demo"

    def run(self, setup, frame_hook=None) -> TakeoverResult:
        return run_in_world(setup, dict(scenario="passive", demo=setup.scenario["demo"]), _model,
                            _run, frame_hook, "skill")


def _model(setup):
    """The skill: loaded from the checkpoint, or the prepared model fitted on the demo."""
    from p2a.model.geogp import GeoGP

    sc = setup.scenario
    t = time.perf_counter()
    if sc["checkpoint"]:
        gp = GeoGP.load(sc["checkpoint"])
    else:
        gp = setup.model.fit(setup.demos["demo"])
    return gp, time.perf_counter() - t


PASSIVE = register(Passive())


def run_passive(scenario=None, sim=None, model=None, frame_hook=None,
                goals=None) -> TakeoverResult:
    """Teleoperation lost → GeoGP completes the skill. See the module docstring.

    Args:
        scenario: overrides of :class:`PassiveSettings` (dict / OmegaConf).
        sim: overrides of :class:`~p2a.sim.physics.world.WorldConfig`.
        model: GeoGP preset name or field dict (default: the project default, "default").
        frame_hook: called with the world after every step (video capture).
        goals: overrides of :class:`~p2a.sim.takeover.outcome.Goals`.

    Every setting is checked first (:class:`~p2a.sim.takeover.settings.SettingError`).

    Example:
        >>> r = run_passive({"demo": "s", "draw_demo": False, "truncate": 5})  # doctest: +SKIP
        >>> r.metrics["outcome"], r.metrics["stop_reason"]                      # doctest: +SKIP
        ('held', 'truncated')
    """
    return PASSIVE(scenario, sim, model, frame_hook, goals)


def _points(shape) -> np.ndarray:
    """A shape's samples: a (T, 2) as it is, a drawing's strokes concatenated."""
    return getattr(shape, "points", shape)


def _draw_demo(world, demo, sc) -> None:
    if hasattr(demo, "strokes"):          # several strokes: the pen lifted between them
        world.place(demo.strokes[0][0])
        travel = world.cfg.travel
        path = stroke_path(world.desired, demo.strokes, travel["lift"], travel["speed"],
                           sc["sample_dt"], world.board.touch_tolerance)
        world.follow(PathReference(path.knots, dt=sc["sample_dt"], ramp=sc["ramp"], t0=world.t),
                     "demo", segment_phases=["demo" if d else "travel" for d in path.down])
        return
    world.place(demo[0])
    knots = np.column_stack([demo, np.zeros(len(demo))])
    world.follow(PathReference(knots, dt=sc["sample_dt"], ramp=sc["ramp"], t0=world.t), "demo")


def _run(setup, world, gp, metrics, wall0) -> TakeoverResult:
    sc, intended = setup.scenario, setup.intended
    if sc["draw_demo"]:
        _draw_demo(world, setup.demos["demo"], sc)
        if not world.stopped:
            world.travel(intended[0])
    else:
        world.place(intended[0])
    if world.stopped:
        return finish(setup, world, metrics, reflex_stop(world), "reflex", wall0)
    tele = _teleoperate(setup, world, gp)
    metrics.update(_link_metrics(tele))
    return _conclude(setup, world, tele, metrics, wall0)


def _teleoperate(setup, world, gp) -> Teleoperation:
    # a drawing's size is that of all its strokes (the model's demo may be one of them)
    demo = gp.demo if setup.drawing is None else setup.demos["demo"]

    def predict(p, max_steps=None):
        pred = gp.predict(p, max_steps)
        return pred, demo, dict(scale=float(pred.transform.scale),
                                angle_deg=float(np.degrees(pred.transform.angle)))

    sc = setup.scenario
    if setup.drawing is not None:
        return _teleoperate_strokes(setup, world, predict)
    return teleoperate(world, sc, setup.intended, predict, sample=_sample_on_board,
                       move=_move_on_board, done_time=sc["done_time"])


def _teleoperate_strokes(setup, world, predict) -> Teleoperation:
    """The operator draws a drawing of several strokes, lifting the pen between them (to
    ``sim.travel.lift``, at ``sim.travel.speed``); the prompt is measured stroke by stroke
    (a stroke ends once the pen is half the lift above the board: touches while it lands
    belong to the stroke it lands on), and the link is cut once the
    operator has drawn ``cut_fraction`` of the drawing's inked length."""
    sc, travel = setup.scenario, world.cfg.travel
    path = stroke_path(world.desired, setup.drawing.strokes, travel["lift"], travel["speed"],
                       sc["sample_dt"], world.board.touch_tolerance)
    rec = StrokeRecorder()

    def sample(world, link, k, t, tick):
        if link.live(t) and (k - link.first_step) % tick == 0:
            pen = world.robot.pen_pose()[0]
            on = world.board.touching(pen)
            lifted = world.board.to_board(pen)[2] > travel["lift"] / 2
            rec.add(t, world.measured_uv() if on else None, lifted)
        return None

    f = sc["cut_fraction"]
    cut = None if f is None else down_fraction_index(path, f) / max(len(path.knots) - 1, 1)
    return teleoperate(world, sc, path.knots, predict, sample=sample, move=_move_in_strokes,
                       done_time=sc["done_time"], prompt_of=rec.drawing, cut_time_fraction=cut)


def _sample_on_board(world, link, k, t, tick):
    """The measured pen (u, v) at the sample ticks of a live link, while it touches the board."""
    if (link.live(t) and (k - link.first_step) % tick == 0
            and world.board.touching(world.robot.pen_pose()[0])):
        return world.measured_uv()
    return None


def _move_on_board(world, p_d, nu):
    """The pen on the board moved by the command ``nu`` (2,); a virtual wall at the drawable
    edge holds it back."""
    nxt = p_d[:2] + nu * world.dt
    held = not world.board.in_workspace(nxt)[0]
    if held:
        nxt, nu = p_d[:2], np.zeros(2)
    return np.array([nxt[0], nxt[1], 0.0]), np.array([nu[0], nu[1], 0.0]), held


def _move_in_strokes(world, p_d, nu):
    """The pen moved by the command ``nu`` (3,: u, v, h), never below the board; a virtual
    wall at the drawable edge holds it back."""
    nxt = p_d + nu * world.dt
    if nxt[2] <= 0.0:                     # on the board: the pen presses no deeper
        nxt[2], nu = 0.0, np.array([nu[0], nu[1], 0.0])
    held = not world.board.in_workspace(nxt[:2])[0]
    if held:
        nxt, nu = p_d.copy(), np.zeros(3)
    return nxt, nu, held


def _link_metrics(tele: Teleoperation) -> dict:
    ch, dog, cut = tele.channel, tele.watchdog, tele.cut
    fires = [e["t"] for e in dog.events]
    return dict(
        cut_time_s=cut, prompt_samples=len(tele.prompt), packets_sent=ch.sent,
        packets_dropped=ch.dropped, packets_rejected=tele.link.rejected,
        operator_blocked_ms=tele.blocked,
        false_alarms=sum(cut is None or f < cut for f in fires),
        watchdog_recoveries=dog.false_alarms, takeover_true=None,
        watchdog_events=[{k_: (None if v is None else round(v, 4)) for k_, v in e.items()}
                         for e in dog.events],
        watchdog_timeout_ms=(dog.timeout_at_fire or dog.timeout) * 1e3)


def _conclude(setup, world, tele: Teleoperation, metrics, wall0) -> TakeoverResult:
    """Judge the teleoperated part; execute the continuation if the arm committed to it."""
    sc, plan, prompt_arr, cut = setup.scenario, tele.plan, tele.prompt, tele.cut
    progress, cmd = tele.link.progress, tele.link.cmd
    here = world.desired[:2].copy()
    if world.stopped:
        return finish(setup, world, metrics, reflex_stop(world), "reflex", wall0, prompt_arr,
                      takeover_at=here, progress=progress)
    if tele.link.finished:
        return finish(setup, world, metrics, Stop("done", "the operator finished the skill; no "
                                                  "takeover needed"), "operator finished",
                      wall0, prompt_arr)
    if plan is None:
        return finish(setup, world, metrics, Stop("held", "run ended without a decision"),
                      "hold: undecided", wall0, prompt_arr, takeover_at=here, progress=progress)
    if cut is not None and plan.t_fire >= cut:
        metrics["watchdog_delay_ms"] = (plan.t_fire - cut) * 1e3
    if plan.prediction is not None:
        metrics.update(**prediction_metrics(plan), **gate_metrics(plan.continuation), **plan.extra)
    if not tele.committed:
        if cmd is None:
            reason = (f"link dead from the start: no packet in {tele.watchdog.connect_timeout:g} s; "
                      "holding at the start")
        else:
            reason = f"link lost: {plan.reason}"
        stop_reason = ("hold: link dead" if cmd is None else plan.continuation.stop
                       if plan.continuation else "hold: no skill recognisable")
        return finish(setup, world, metrics, Stop("held", reason), stop_reason, wall0,
                      prompt_arr, takeover_at=here, progress=progress)

    cont = plan.continuation
    metrics["takeover_true"] = cut is not None and plan.t_fire >= cut
    stop, stop_reason = execute_plan(world, plan, sc, metrics)
    metrics["packets_after_takeover"] = sum(p.valid for p in tele.channel.receive(world.t))
    drawn, travel = (cont.knots[:, :2], None) if cont.path is None else cont.path.lines()
    return finish(setup, world, metrics, stop, stop_reason, wall0, prompt_arr, drawn,
                  cont.knots[0, :2], progress, travel=travel)
