"""The autonomous path after a takeover: from the held pen into the prediction, cut where
the prediction stops being trusted or the arm cannot follow it. Nothing is clipped: a path
that leaves the board or the arm's reach ends before it does."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from p2a.sim.physics.reference import PathReference
from p2a.sim.takeover.gate import Gate, GateDecision, retime, retime_progress, skill_size
from p2a.sim.takeover.reach import Reach, check_path
from p2a.sim.takeover.strokes import LIFT, StrokePath, split_at, stroke_path

__all__ = ["Continuation", "plan_continuation", "Plan", "plan_takeover", "execute"]


@dataclass
class Continuation:
    """What the arm will execute after a takeover.

    Attributes:
        knots: (K, 3) board knots (u, v, h), the held pen first, one per sample period;
            K = 1 means stay put.
        stop: why it ends: ``"end"`` (the prediction's end), ``"gated"`` (the tube grew too
            wide), ``"truncated"``, ``"off_board"``, ``"unreachable"``, ``"singular"``,
            ``"joint_limit"`` or ``"refused"``.
        reason: one line saying so.
        planned: knots planned before the reach check cut them.
        reach: the reach check of the planned knots.
        gate: the tube gate's decision (None when there was nothing to gate).
        speed: (K − 1,) speed of each knot-to-knot segment, 1 = the prediction's own pace.
        path: for a continuation of several strokes, which knot draws which stroke and which
            travels with the pen up (:class:`~p2a.sim.takeover.strokes.StrokePath`); None
            for one stroke (the pen stays down).

    Example:
        >>> c = Continuation(np.zeros((1, 3)), "refused", "refused", 5,
        ...                  Reach(0, 5, "off_board", "leaves the board", 0.0, 0))
        >>> c.samples, c.slowed
        (0, 0)
    """

    knots: np.ndarray
    stop: str
    reason: str
    planned: int
    reach: Reach | None
    gate: GateDecision | None = None
    speed: np.ndarray = field(default_factory=lambda: np.zeros(0))
    path: StrokePath | None = None

    @property
    def samples(self) -> int:
        """Predicted samples that will be executed (the held pose, and for several strokes
        the travel knots and dwells, not counted)."""
        if self.path is not None:
            return int(np.count_nonzero(self.path.source[1:] >= 0))
        return len(self.knots) - 1

    @property
    def partial(self) -> bool:
        return self.stop != "end"

    @property
    def slowed(self) -> int:
        """Executed samples the gate slowed down."""
        return int(np.count_nonzero(self.speed < 1.0))

    def timed(self, dt: float) -> np.ndarray:
        """The knots retimed so that slowed segments take longer, one knot per ``dt``."""
        return retime(self.knots, self.speed, dt)

    def timed_phases(self, dt: float, down: str = "auto", up: str = LIFT) -> list | None:
        """The ink phase of each segment of :meth:`timed`'s knots: ``down`` where the pen
        draws, ``up`` where it travels between strokes (None: one stroke, all ``down``)."""
        if self.path is None or len(self.knots) < 2:
            return None
        u = retime_progress(self.speed, dt) if len(self.speed) else np.arange(len(self.knots))
        mid = np.minimum(((u[:-1] + u[1:]) / 2).astype(int), len(self.knots) - 2)
        pen = self.path.down[mid]
        return [down if p else up for p in pen]


def _blend(hold: np.ndarray, prompt_last, P: np.ndarray, blend_samples: int):
    """Drop predicted samples already passed and blend the offset between the held pen and
    the prediction out over ``blend_samples`` (a smoothstep), so the arm does not jump.
    Returns the blended samples and the index in ``P`` of the first one kept."""
    path = np.vstack([prompt_last, P])
    near = int(np.argmin(np.linalg.norm(path[: min(len(path), 12)] - hold, axis=1)))
    first = near if near + 1 < len(path) else len(P) - 1
    P = P[first:]
    offset = hold - path[near]
    w = 1.0 - np.clip(np.arange(1, len(P) + 1) / max(int(blend_samples), 1), 0.0, 1.0)
    return P + offset * (w * w * (3 - 2 * w))[:, None], first


def _hold_only(world, stop: str, reason: str, gate=None, dim: int = 2) -> Continuation:
    knots = np.array([world.desired.copy() if dim == 3 else [*world.desired[:2], 0.0]])
    return Continuation(knots, stop, reason, 1, check_path(world, knots), gate)


def _board_knots(hold: np.ndarray, P: np.ndarray) -> np.ndarray:
    """(K, 3) board knots from the held pen and the prediction: a planar prediction is on
    the board (h = 0); a spatial one (u, v, h) is used as it is."""
    path = np.vstack([hold, P])
    return path if path.shape[1] == 3 else np.column_stack([path, np.zeros(len(path))])


def _gated(pred, sc: dict, size: float):
    """The tube gate and the truncation of a prediction: (decision, executable samples n,
    speed (≥ n,), stop, the reason it was cut or None); ``ValueError`` without a tube."""
    n_all = len(np.asarray(pred.positions, float))
    gate = Gate(**sc["gate"])
    decision = gate.decide(pred.tube(gate.level), size) if n_all else None
    stop, cut_at, n = "end", None, n_all
    speed = np.ones(n_all) if decision is None else decision.speed
    if decision is not None and decision.held:
        n, stop = decision.executable, "gated"
        cut_at = f"held where the prediction stops being trusted: {decision.reason}"
    if sc.get("truncate") and n > int(sc["truncate"]):
        n, stop = int(sc["truncate"]), "truncated"
        cut_at = f"truncate={sc['truncate']}"
    return decision, n, speed, stop, cut_at


def plan_continuation(world, pred, prompt_last, sc: dict, size: float) -> Continuation:
    """Knots for the autonomous path, gated by the prediction's tube and checked against the
    board and the arm before it draws any of it. A planar prediction (H, 2) is drawn on the
    board; a spatial one (H, 3) is followed in the board frame (u, v, h). A prediction of
    several strokes (``pred.strokes``) lifts the pen between them (:func:`_plan_strokes`).

    ``size``: the skill's size on the board (:func:`~p2a.sim.takeover.gate.skill_size`);
    ``sc``: scenario settings (``gate``, ``truncate``, ``blend_samples``, ``infeasible``).
    The gate (:class:`~p2a.sim.takeover.gate.Gate`) slows the arm where the tube is wide and ends the
    path where it is too wide. With ``infeasible="prefix"`` a path the arm cannot execute is
    cut before its first bad knot; with ``"refuse"`` nothing of it is executed.
    """
    P = np.asarray(pred.positions, float)
    dim = P.shape[1] if P.ndim == 2 else 2
    try:
        decision, n, speed, stop, cut_at = _gated(pred, sc, size)
    except ValueError as e:       # no calibrated tube: no measure of trust, nothing to execute
        return _hold_only(world, "gated", f"nothing to execute: {e}; holding", dim=dim)
    if len(getattr(pred, "strokes", None) or ()) > 1:
        return _plan_strokes(world, pred, prompt_last, sc, (decision, n, speed, stop, cut_at))
    P = P[:n]
    reason = "executed the whole continuation"
    if len(P) == 0:
        return _hold_only(world, stop, f"nothing to execute ({cut_at}); holding", decision, dim)
    hold = world.desired[:dim].copy()
    P, first = _blend(hold, prompt_last, P, sc["blend_samples"])
    speed = speed[first:first + len(P)]
    knots = _board_knots(hold, P)
    if cut_at:
        reason = (f"executed {len(P)} predicted samples and held ({cut_at})" if stop != "gated"
                  else f"{cut_at}; executed {len(P)} samples")
    return _reach_checked(world, Continuation(knots, stop, reason, len(knots), None, decision,
                                              speed), sc)


def _reach_checked(world, cont: Continuation, sc: dict) -> Continuation:
    """``cont`` with its reach check: as it is when the arm can execute all of it, else its
    feasible prefix (``infeasible="prefix"``; a path of strokes ends at the end of the last
    knot on the board before it) or nothing (``"refuse"``)."""
    knots = cont.knots
    reach = check_path(world, knots)
    cont.reach = reach
    if reach.ok:
        return cont
    n = reach.feasible
    if cont.path is not None:
        on = np.nonzero(cont.path.stroke[:n] >= 0)[0]
        n = int(on[-1]) + 1 if len(on) else 0
    if sc.get("infeasible", "prefix") == "refuse" or n < 2:
        return Continuation(knots[:1], "refused", f"refused the continuation: it "
                            f"{reach.reason}; holding", len(knots), reach, cont.gate,
                            path=None if cont.path is None else cont.path.prefix(1))
    return Continuation(knots[:n], reach.kind, f"continuation {reach.reason}: executed the "
                        f"feasible prefix ({n - 1} of {len(knots) - 1} samples) and held",
                        len(knots), reach, cont.gate, cont.speed[:n - 1],
                        None if cont.path is None else cont.path.prefix(n))


def _plan_strokes(world, pred, prompt_last, sc: dict, gated) -> Continuation:
    """The continuation of a prediction of several strokes: the executable samples (``gated``:
    what :func:`_gated` said) drawn stroke by stroke, the held pen blended into the rest of
    the prompt's stroke, the pen lifted to ``world.cfg.travel["lift"]`` between strokes and
    carried across at ``travel["speed"]`` (:func:`~p2a.sim.takeover.strokes.stroke_path`)."""
    decision, n, speed, stop, cut_at = gated
    lengths = [len(s) for s in pred.strokes]
    ranges = split_at(lengths, n)
    P = np.column_stack([np.asarray(pred.positions, float)[:n, :2], np.zeros(n)])
    hold = world.desired.copy()
    touch = world.board.touch_tolerance
    pieces, source0 = [P[a:b] for a, b in ranges], 0
    if len(pieces[0]) and abs(hold[2]) <= touch:
        # on the board: blended as one stroke is (plan_continuation), so that a head of the
        # plan within this stroke begins as the whole plan does
        hold[2] = 0.0
        blended, source0 = _blend(hold[:2], prompt_last, pieces[0][:, :2], sc["blend_samples"])
        pieces[0] = np.column_stack([blended, np.zeros(len(blended))])
    if not sum(len(p) for p in pieces):
        return _hold_only(world, stop, f"nothing to execute ({cut_at}); holding", decision)
    travel = world.cfg.travel
    path = stroke_path(hold, pieces, travel["lift"], travel["speed"], sc["sample_dt"], touch)
    # the blend dropped ``source0`` samples already passed: sources index the prediction
    path = StrokePath(path.knots, path.stroke, np.where(path.source >= 0, path.source + source0, -1))
    drawn = path.n_strokes
    reason = (f"executed the whole continuation ({drawn} strokes, the pen lifted between them)"
              if not cut_at else f"{cut_at}; executed {int(np.sum(path.source >= 0))} samples "
              f"in {drawn} strokes and held")
    cont = Continuation(path.knots, stop, reason, len(path.knots), None, decision,
                        path.segment_speed(speed), path)
    return _reach_checked(world, cont, sc)


@dataclass
class Plan:
    """A takeover decided at ``t_fire``: the continuation (None when nothing could be
    predicted), why not, and when the arm may start (after the computing time, in sim time).

    ``executable``: there is something to execute; ``prediction``: the model's output;
    ``predict_ms``, ``plan_ms``: the whole continuation's computing time; ``head_samples``:
    the predicted samples the arm started on before the rest was ready (0: it waited for the
    whole plan), ``head_ms`` the time they took (see :func:`plan_takeover`)."""

    t_fire: float
    commit_at: float
    continuation: Continuation | None
    reason: str
    prediction: object = None
    extra: dict | None = None
    predict_ms: float = 0.0
    plan_ms: float = 0.0
    head_samples: int = 0
    head_ms: float | None = None

    @property
    def executable(self) -> bool:
        return self.continuation is not None and self.continuation.samples > 0


def plan_takeover(world, predict, prompt: np.ndarray, sc: dict) -> Plan:
    """Predict (``predict(prompt, max_steps=None)`` -> (prediction, the skill's
    demonstration (T, d), extra dict); ``ValueError``: nothing recognisable), plan, gate and
    check the continuation. Wall time spent is charged to the simulation: the arm may start
    at ``commit_at`` = now + that time, on the 1 ms grid.

    With ``sc["head_samples"]`` = n > 0 (and ``infeasible="prefix"``) the arm does not wait
    for the whole plan, as a controller that plans while it moves would not: the first n
    predicted samples are predicted, gated and checked first, and the arm starts on them;
    the whole continuation is computed after (from scratch, the head included) and must be
    ready before the arm has drawn the head. The head is used only when the whole plan
    begins with exactly its knots and speeds (the rollout, its tube, the gate and the reach
    check are causal, so it does unless the head ended differently), and only when the
    whole plan took no longer than drawing the head; otherwise the arm waits for both."""
    t_fire = world.t
    if len(prompt) < sc.get("min_prompt", 0):
        return Plan(t_fire, t_fire, None, f"no skill recognisable after {len(prompt)} prompt "
                    f"samples (the takeover needs at least {sc['min_prompt']}); holding")
    head, head_s = _planned_head(world, predict, prompt, sc)
    w = time.perf_counter()
    try:
        pred, demo, extra = predict(prompt)
    except ValueError as e:
        return Plan(t_fire, t_fire, None, f"no skill recognisable after {len(prompt)} prompt "
                    f"samples ({e}); holding")
    predict_s = time.perf_counter() - w
    cont = plan_continuation(world, pred, _last(prompt), sc, skill_size(demo, pred.transform.scale))
    plan_s = time.perf_counter() - w - predict_s
    whole_s = predict_s + plan_s
    start_s, started_on = head_s + whole_s, 0
    if (head is not None and head.samples > 0 and _begins_with(cont, head)
            and whole_s <= (len(head.timed(sc["sample_dt"])) - 1) * sc["sample_dt"]):
        start_s, started_on = head_s, head.samples
    wait = math.ceil(start_s / world.dt - 1e-9) * world.dt
    return Plan(t_fire, t_fire + wait, cont, cont.reason, pred, extra, predict_s * 1e3,
                plan_s * 1e3, started_on, head_s * 1e3 if head_s else None)


def _planned_head(world, predict, prompt: np.ndarray, sc: dict):
    """The continuation of the first ``head_samples`` predicted samples and the seconds it
    took; (None, 0) when there is to be no head (none asked for, or ``infeasible="refuse"``,
    which must see the whole path first), (None, seconds) when nothing was recognisable."""
    n = int(sc.get("head_samples") or 0)
    if n <= 0 or sc.get("infeasible", "prefix") != "prefix":
        return None, 0.0
    w = time.perf_counter()
    try:
        pred, demo, _ = predict(prompt, max_steps=n)
    except ValueError:
        return None, time.perf_counter() - w
    head = plan_continuation(world, pred, _last(prompt), sc, skill_size(demo, pred.transform.scale))
    return head, time.perf_counter() - w


def _last(prompt) -> np.ndarray:
    """The prompt's last sample: of its last stroke, for a drawing of several strokes."""
    return prompt.strokes[-1][-1] if hasattr(prompt, "strokes") else prompt[-1]


def _begins_with(cont: Continuation, head: Continuation, atol: float = 1e-9) -> bool:
    """The whole continuation starts with the head's knots and speeds (to ``atol`` m)."""
    n = len(head.knots)
    return (len(cont.knots) >= n
            and np.allclose(cont.knots[:n], head.knots, rtol=0.0, atol=atol)
            and np.allclose(cont.speed[:n - 1], head.speed[:n - 1], rtol=0.0, atol=atol))


def execute(world, cont: Continuation, sc: dict) -> float:
    """Run the continuation (phase ``"auto"``), slowed where the gate says; returns the
    tracking RMS in mm."""
    ref = PathReference(cont.timed(sc["sample_dt"]), dt=sc["sample_dt"], ramp=sc["ramp"],
                        t0=world.t)
    err = world.follow(ref, "auto", track=True, segment_phases=cont.timed_phases(sc["sample_dt"]))
    return float(np.sqrt(np.mean(err ** 2)) * 1e3) if len(err) else float("nan")
