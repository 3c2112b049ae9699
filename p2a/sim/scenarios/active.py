"""Active takeover (paper §IV-C): the operator drags the compliant arm along the start of a
skill and lets go; the release is detected from the estimated external force, the skill
classified from a library, the continuation checked against the board and the arm, and the
arm completes what it can."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from p2a.sim.network.teleop import HandDrag, ReleaseDetector
from p2a.sim.scenarios.base import Scenario, register
from p2a.sim.takeover.continuation import plan_takeover
from p2a.sim.takeover.outcome import Stop, takeover_index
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
    Hand,
    Intended,
    KeepDrawing,
    OnBoardSettings,
    Release,
    SettingError,
    boolean,
    demo_name,
    nested,
    number,
    optional,
    setting,
    text,
)
from p2a.sim.takeover.setup import board_drawing, on_board, similarity
from p2a.sim.takeover.strokes import StrokeRecorder, down_fraction_index, stroke_path

__all__ = ["ActiveSettings", "Active", "ACTIVE", "run_active"]


def _bundled_rule(v):
    """A rule: ``v`` names a bundled open-set rule (``p2a/_open_set/<v>.json``)."""
    from p2a.skills.open_set import load_open_set

    if not isinstance(v, str):
        return "must be the name of a bundled open-set rule or null"
    try:
        load_open_set(v)
    except ValueError as e:
        return f"is not a bundled open-set rule ({str(e).split('; ')[-1]})"
    return None


@dataclass
class ActiveSettings(OnBoardSettings):
    """The active takeover's settings and their defaults (``scenario=active``): the
    ``library`` (skill name → where its demonstration's centroid sits, (u, v)), the ``skill``
    the operator starts, drawn as ``intended``; the hand lets go after ``release_fraction``
    of the drawing time, and the run holds if no release is detected ``release_timeout`` s
    after it; ``release``: grip force thresholds (N) and dwell (s) of the estimated external
    force; ``keep_drawing``: released before the library committed, the arm says "keep
    drawing" and the operator takes the pen again. ``open_set``: the library's open-set rule
    (a bundled name of :mod:`p2a.skills.open_set`; null: off, every prompt is some skill);
    while it finds no skill that fits, the arm holds. A library loaded from ``checkpoint`` (a
    saved :class:`~p2a.skills.library.SkillLibrary`, whose skills need not be bundled demos:
    ``library`` places those it names, else all of them in a row) keeps the rule it was saved
    with, unless this is null.

    >>> ActiveSettings().library["s"], ActiveSettings().intended.scale
    ([-0.06, 0.0], 1.2)
    """

    name: str = setting("active", text)
    # skill name -> where its demonstration's centroid sits (u, v); checked in cross_check
    library: dict[str, list[float]] = setting({"alpha": [-0.2, 0.02], "s": [-0.06, 0.0]})
    skill: str = setting("s", text)
    draw_demo: bool = setting(False, boolean)
    intended: Intended = nested(Intended, scale=1.2, angle_deg=-15.0, at=[0.15, 0.0])
    release_fraction: float = setting(0.45, number(0, 1, lo_open=True))
    hand: Hand = nested(Hand)
    release: Release = nested(Release)
    release_timeout: float = setting(1.0, POSITIVE)
    keep_drawing: KeepDrawing = nested(KeepDrawing)
    open_set: str | None = setting("default", optional(_bundled_rule))

    @classmethod
    def cross_check(cls, sc: dict, prefix: str) -> None:
        super().cross_check(sc, prefix)
        lib = sc["library"]
        if not isinstance(lib, dict) or not lib:
            raise SettingError(f"{prefix}.library", lib, "must map skill names to positions (u, v)")
        for skill, at in lib.items():
            # a library checkpoint's skills need not be bundled demos (place() reads them)
            if demo_name(skill) and not sc["checkpoint"]:
                raise SettingError(f"{prefix}.library", skill, demo_name(skill))
            if VEC2(at):
                raise SettingError(f"{prefix}.library.{skill}", at, VEC2(at))
        if sc["skill"] not in lib and not sc["checkpoint"]:
            raise SettingError(f"{prefix}.skill", sc["skill"],
                               f"is not in the library ({', '.join(lib)})")
        if sc["release"]["release_force"] >= sc["release"]["hold_force"]:
            raise SettingError(f"{prefix}.release.release_force", sc["release"]["release_force"],
                               f"must be below release.hold_force={sc['release']['hold_force']:g}")


class Active(Scenario):
    """Drag and release → classify the skill → complete it (the module docstring)."""

    name, schema = "active", ActiveSettings
    summary = ("the operator drags the compliant arm and lets go; the skill is classified "
               "from the library and completed")

    def place(self, sc, board):
        if sc["checkpoint"]:
            demos = _checkpoint_demos(sc)
        else:
            demos = {k: similarity(board_drawing(k), at=at) for k, at in sc["library"].items()}
        intended = similarity(demos[sc["skill"]], **sc["intended"])
        on_board(board, getattr(intended, "points", intended)[:1], "scenario.intended.at",
                 sc["intended"]["at"], "the intended shape's start")
        return demos, intended, sc["skill"]

    def run(self, setup, frame_hook=None) -> TakeoverResult:
        return run_in_world(setup, dict(scenario="active", skill_true=setup.skill), _library,
                            _run, frame_hook, "skills")


#: where a library checkpoint's skills sit when ``scenario.library`` names none of them: in a
#: row along the board's left half, 12 cm apart (u), at v = 0
ROW_START, ROW_STEP = -0.24, 0.12


def _checkpoint_demos(sc) -> dict:
    """The demonstrations (first renditions) of a library checkpoint's skills on the board:
    those ``scenario.library`` names, where it puts them, or else every skill, in a row
    (``ROW_START``, ``ROW_STEP``). ``SettingError`` for a file that is no library checkpoint
    or that lacks ``scenario.skill``."""
    from p2a.skills.library import SkillLibrary

    try:
        lib = SkillLibrary.load(sc["checkpoint"])
    except ValueError as exc:
        raise SettingError("scenario.checkpoint", sc["checkpoint"], str(exc)) from None
    if sc["skill"] not in lib:
        raise SettingError("scenario.skill", sc["skill"],
                           f"is not in the checkpoint's library ({', '.join(lib.names)})")
    named = {k: at for k, at in sc["library"].items() if k in lib}
    if not named:
        named = {k: [ROW_START + i * ROW_STEP, 0.0] for i, k in enumerate(lib.names)}
    if sc["skill"] not in named:
        named[sc["skill"]] = [ROW_START + len(named) * ROW_STEP, 0.0]
    return {k: similarity(lib[k].demo, at=at) for k, at in named.items()}


def _library(setup):
    """The library: loaded from the checkpoint, or one skill per demonstration, each a model
    of the prepared model's config; ``scenario.open_set`` null turns its open-set rule off."""
    from p2a.skills.library import SkillLibrary

    sc = setup.scenario
    t = time.perf_counter()
    if sc["checkpoint"]:
        lib = SkillLibrary.load(sc["checkpoint"])
        if sc["skill"] not in lib:
            raise ValueError(f"checkpoint {sc['checkpoint']} has no skill {sc['skill']!r} "
                             f"(it holds {', '.join(lib.names)})")
        if sc["open_set"] is None:
            lib.open_set = None
    else:
        lib = SkillLibrary(model=setup.model.config, open_set=sc["open_set"])
        for name, d in setup.demos.items():
            lib.add(name, d)
    return lib, time.perf_counter() - t


class _LiveCommit:
    """Classifies the prompt as it grows (one call per prompt sample, from the skills' fewest
    usable samples on) and remembers since when the library has been committed to the skill
    it holds at the release, without a break: how much of the skill had been drawn then, and
    with which skill (None: not committed at the release). The probabilities reported are
    those of the classification the arm acted on (``probabilities_at_commit``, set by the
    takeover), not those of this first commit."""

    def __init__(self, lib, skill_samples: int):
        self.lib, self.skill_samples = lib, skill_samples
        self.need = max(lib[n].min_prompt for n in lib.names)
        self.first = None
        self.at_release = None
        self.samples = 0                # prompt samples the last classification saw

    def update(self, prompt) -> None:
        if len(prompt) < self.need:
            return
        try:
            c = self.lib.classify(prompt if hasattr(prompt, "strokes") else np.array(prompt))
        except ValueError:              # a prompt that has not moved yet
            return
        self.at_release, self.samples = c, len(prompt)
        if not c.committed or (self.first is not None and self.first[1].skill != c.skill):
            self.first = None
        if c.committed and self.first is None:
            self.first = (len(prompt), c)

    def classification_of(self, prompt: np.ndarray):
        """The library's classification of ``prompt``: the last live one when it saw exactly
        these samples (the takeover need not classify again), else a fresh one."""
        if self.at_release is not None and self.samples == len(prompt):
            return self.at_release
        return self.lib.classify(prompt)

    def metrics(self) -> dict:
        out = {"committed_at_release": bool(self.at_release and self.at_release.committed)}
        if self.first is None:
            return dict(out, prompt_fraction_at_commit=None, skill_at_commit=None,
                        probabilities_at_commit=None)
        n, c = self.first
        return dict(out, prompt_fraction_at_commit=n / self.skill_samples, skill_at_commit=c.skill,
                    probabilities_at_commit=None)   # the takeover's, once the arm commits


ACTIVE = register(Active())


def run_active(scenario=None, sim=None, model=None, frame_hook=None,
               goals=None) -> TakeoverResult:
    """Drag and release → classify the skill → complete it. See the module docstring.

    Args:
        scenario: overrides of :class:`ActiveSettings`.
        sim, model, frame_hook, goals: as for :func:`~p2a.sim.scenarios.passive.run_passive`.
    """
    return ACTIVE(scenario, sim, model, frame_hook, goals)


def _drag(world, sc: dict, hand: HandDrag, release_time: float, prompt: list,
          live: _LiveCommit) -> ReleaseDetector:
    """The hand drags the compliant arm until it lets go (or ``release_timeout`` after
    ``release_time``); the measured pen samples while it holds are appended to ``prompt``."""
    det = ReleaseDetector(dt=world.dt, **sc["release"])
    world.set_compliant(True)
    t_start = world.t
    tick = max(int(round(sc["sample_dt"] / world.dt)), 1)
    axes = world.board.R[:, :2]
    k = 0
    while world.t < release_time + sc["release_timeout"] and not world.stopped:
        t = world.t
        pen = world.pen_board()
        m = world.last_model
        v_uv = (axes.T @ (m.J[:3] @ m.dq)) if m is not None else np.zeros(2)
        f = hand.force(t - t_start, pen[:2], v_uv)
        if k % tick == 0 and det.held:
            _record(world, prompt, live, t)
        # no stiffness in u, v: p_d follows the pen; the hand holds its height
        p_d = np.array([pen[0], pen[1], hand.height(t - t_start)])
        m = world.step(p_d, phase="prompt", push_uv=f)
        k += 1
        if _hand_holds(hand, t - t_start):
            det.hold()
        if det.update(world.t, m.M, m.J, m.h, m.dq, world.last_tau, axes):
            break
    world.set_compliant(False)
    return det


#: s after the hand has put the pen down on a stroke, or before it lifts it, during which it
#: still counts as holding it (the planar force builds up again as the stroke starts from
#: rest, and falls away as the pen catches up with the hand at the stroke's end)
LANDING = 0.2


def _hand_holds(hand: HandDrag, t: float) -> bool:
    """Whether the hand is known to hold the pen at ``t`` (s into the drag), whatever the
    planar force says: it lifts the pen between strokes, is about to (it stops at the stroke's
    end first, the pen catching up), or has landed it within :data:`LANDING` s.

    >>> up = [[0.0, 0.0, 0.01]] * 20                      # a lift from 0.5 s to 1.45 s
    >>> hop = HandDrag([[0.0, 0.0, 0.0]] * 10 + up + [[0.0, 0.0, 0.0]] * 20, dt=0.05)
    >>> [_hand_holds(hop, t) for t in (0.2, 0.4, 1.0, 1.6, 2.0)]
    [False, True, True, True, False]
    """
    return max(hand.height(t + d) for d in (-LANDING, 0.0, LANDING)) > 0.0


def _record(world, prompt, live: _LiveCommit, t: float) -> None:
    """A prompt sample where the pen touches the board, classified live: appended to a list
    (one stroke) or to a :class:`~p2a.sim.takeover.strokes.StrokeRecorder` (several, where
    the pen lifted half ``sim.travel.lift`` ends a stroke)."""
    pen = world.robot.pen_pose()[0]
    on = world.board.touching(pen)
    if isinstance(prompt, StrokeRecorder):
        lifted = world.board.to_board(pen)[2] > world.cfg.travel["lift"] / 2
        prompt.add(t, world.measured_uv() if on else None, lifted)
        if on:
            live.update(prompt.drawing())
    elif on:
        prompt.append(world.measured_uv())
        live.update(prompt)


def _current(prompt):
    """The prompt so far: (k, 2) from a list, a Drawing from a recorder of several strokes."""
    if isinstance(prompt, StrokeRecorder):
        return prompt.drawing()
    return np.array(prompt) if prompt else np.zeros((0, 2))


def _hand_path(setup, world) -> tuple[np.ndarray, float]:
    """The path the hand drags the pen along and the share of its time after which it lets
    go: the intended shape and ``release_fraction``, or for several strokes the pen lifted
    between them (``sim.travel``), let go once ``release_fraction`` of the inked length is
    drawn."""
    sc = setup.scenario
    if setup.drawing is None:
        return setup.intended, sc["release_fraction"]
    travel = world.cfg.travel
    # the hand walks the knots ``hand.speed`` times as fast as they are spaced: its travel
    # between strokes (and its slow landing) is spaced for that, so that it moves at
    # ``travel.speed`` and lands at the approach speed however fast it writes
    path = stroke_path(world.desired, setup.drawing.strokes, travel["lift"], travel["speed"],
                       sc["sample_dt"] / sc["hand"].get("speed", 1.0), world.board.touch_tolerance)
    n = max(len(path.knots) - 1, 1)
    return path.knots, down_fraction_index(path, sc["release_fraction"]) / n


def _hand(sc: dict, path: np.ndarray, fraction_of: int, fraction: float) -> tuple[HandDrag, float]:
    """A hand dragging along ``path`` that lets go after ``fraction`` of a skill of
    ``fraction_of`` samples; returns it and its release delay (s)."""
    cfg = dict(sc["hand"])
    speed = cfg.pop("speed", 1.0)
    delay = fraction * (fraction_of - 1) * sc["sample_dt"] / speed
    return HandDrag(path, dt=sc["sample_dt"], release_time=delay, speed=speed, **cfg), delay


def _drag_until_released(setup, world, lib, metrics):
    """The operator drags the pen along the skill and lets go; released before the library
    committed, the arm says "keep drawing", stays compliant, and the operator takes the pen
    again (at most ``keep_drawing.retries`` times). Returns the release detector, the prompt
    samples, the live commit tracker, the last planned release time and where the hand got
    to on the intended path."""
    sc, intended = setup.scenario, setup.intended
    world.place(intended[0])
    path, fraction = _hand_path(setup, world)
    hand, delay = _hand(sc, path, len(path), fraction)
    release_time = world.t + delay
    prompt = [] if setup.drawing is None else StrokeRecorder()
    live = _LiveCommit(lib, len(intended))
    det = _drag(world, sc, hand, release_time, prompt, live)
    progress = int(round(fraction * (len(path) - 1)))   # where the hand got to
    metrics["keep_drawing"] = 0
    kd = sc["keep_drawing"]
    while (det.released_at is not None and not world.stopped and metrics["keep_drawing"] < kd["retries"]
           and not (live.at_release is not None and live.at_release.committed)):
        metrics["keep_drawing"] += 1
        world.set_compliant(True)
        world.hold(kd["regrab_delay"], "prompt")
        world.set_compliant(False)
        j = takeover_index(path, world.pen_board()[:path.shape[1]], progress)
        hand, delay = _hand(sc, path[j:], len(path), kd["extra_fraction"])
        release_time = world.t + delay
        det = _drag(world, sc, hand, release_time, prompt, live)
        progress = min(j + int(round(kd["extra_fraction"] * (len(path) - 1))), len(path) - 1)
    return det, prompt, live, release_time, progress


def _run(setup, world, lib, metrics, wall0) -> TakeoverResult:
    sc = setup.scenario
    det, prompt, live, release_time, progress = _drag_until_released(setup, world, lib, metrics)
    prompt_arr = _current(prompt)
    metrics.update(prompt_samples=len(prompt_arr), release_time_s=release_time, **live.metrics())
    here = world.pen_board()[:2]
    if world.stopped:
        return finish(setup, world, metrics, reflex_stop(world), "reflex", wall0, prompt_arr,
                      takeover_at=here, progress=progress)
    if det.released_at is None:
        world.hold(sc["hold_time"], "auto")
        return finish(setup, world, metrics, Stop("held", "release not detected; holding"),
                      "hold: release not detected", wall0, prompt_arr, takeover_at=here,
                      progress=progress)
    metrics["release_detection_ms"] = (det.released_at - release_time) * 1e3
    world.desired = world.pen_board() * [1, 1, 0]      # hold where the operator left it

    def predict(p, max_steps=None):
        c = live.classification_of(p)
        if not c.committed:   # wait for more prompt: the arm holds and says why
            why = (f"no skill fits (best {c.best})" if c.unknown
                   else f"ambiguous between skills {c.probabilities}")
            raise ValueError(f"not committed, keep drawing: {why}")
        info = dict(skill=c.skill, ambiguous=bool(c.ambiguous),
                    # the probabilities of the classification the arm acts on
                    probabilities_at_commit={k_: float(v) for k_, v in c.probabilities.items()},
                    scores={k_: float(v) for k_, v in c.scores.items()})
        skill = lib[c.skill]   # continued from the alignment the classification found
        # a drawing's size is that of all its strokes
        demo = skill.demo if setup.drawing is None else setup.demos.get(c.skill, skill.demo)
        return skill.predict(p, max_steps, alignment=c.alignment_for(c.skill)), demo, info

    plan = plan_takeover(world, predict, prompt_arr, sc)
    world.hold(plan.commit_at - world.t, "auto")       # the arm holds while the computer thinks
    if plan.prediction is not None:
        metrics.update(plan.extra, **prediction_metrics(plan), **gate_metrics(plan.continuation))
    if not plan.executable:
        world.hold(sc["hold_time"], "auto")
        reason = f"released: {plan.reason}"
        stop_reason = (plan.continuation.stop if plan.continuation is not None
                       else "hold: no skill recognisable")
        return finish(setup, world, metrics, Stop("held", reason), stop_reason, wall0,
                      prompt_arr, takeover_at=world.desired[:2], progress=progress)
    cont = plan.continuation
    stop, stop_reason = execute_plan(world, plan, sc, metrics)
    drawn, travel = (cont.knots[:, :2], None) if cont.path is None else cont.path.lines()
    return finish(setup, world, metrics, stop, stop_reason, wall0, prompt_arr, drawn,
                  cont.knots[0, :2], progress, travel=travel)
