"""The autonomous path after a takeover: from the held pen into the prediction, cut where
the prediction stops being trusted or the arm cannot follow it. Nothing is clipped: a path
that leaves the board or the arm's reach ends before it does."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .reach import Reach, check_path
from .reference import PathReference

__all__ = ["Continuation", "plan_continuation", "Plan", "plan_takeover", "execute"]


@dataclass
class Continuation:
    """What the arm will execute after a takeover.

    Attributes:
        knots: (K, 3) board knots (u, v, h), the held pen first; K = 1 means stay put.
        stop: why it ends: ``"end"`` (the prediction's end), ``"uncertain"``, ``"truncated"``,
            ``"off_board"``, ``"unreachable"``, ``"joint_limit"`` or ``"refused"``.
        reason: one line saying so.
        planned: knots planned before the reach check cut them.
        reach: the reach check of the planned knots.

    Example:
        >>> c = Continuation(np.zeros((1, 3)), "refused", "refused", 5,
        ...                  Reach(0, 5, "off_board", "leaves the board", 0.0, 0))
        >>> c.samples
        0
    """

    knots: np.ndarray
    stop: str
    reason: str
    planned: int
    reach: Reach

    @property
    def samples(self) -> int:
        """Predicted samples that will be executed (the held pose not counted)."""
        return len(self.knots) - 1

    @property
    def partial(self) -> bool:
        return self.stop != "end"


def _blend(hold: np.ndarray, prompt_last, P: np.ndarray, blend_samples: int) -> np.ndarray:
    """Drop predicted samples already passed and blend the offset between the held pen and
    the prediction out over ``blend_samples`` (a smoothstep), so the arm does not jump."""
    path = np.vstack([prompt_last, P])
    near = int(np.argmin(np.linalg.norm(path[: min(len(path), 12)] - hold, axis=1)))
    P = path[near + 1:] if near + 1 < len(path) else path[-1:]
    offset = hold - path[near]
    w = 1.0 - np.clip(np.arange(1, len(P) + 1) / max(int(blend_samples), 1), 0.0, 1.0)
    return P + offset * (w * w * (3 - 2 * w))[:, None]


def plan_continuation(world, pred, prompt_last, sc: dict) -> Continuation:
    """Knots for the autonomous path, checked against the board and the arm before any motion.

    ``sc``: scenario settings (``max_std``, ``truncate``, ``blend_samples``, ``infeasible``);
    ``max_std`` None: the model's ``delta_sigma``.
    With ``infeasible="prefix"`` a path the arm cannot execute is cut before its first bad
    knot; with ``"refuse"`` nothing of it is executed.
    """
    P = np.asarray(pred.positions, float)
    stop, reason = "end", "executed the whole continuation"
    cut_at = None
    if len(P):
        std = np.linalg.norm(np.asarray(pred.std, float), axis=1)
        limit = sc.get("max_std")
        limit = pred.info.get("delta_sigma", np.inf) if limit is None else float(limit)
        bad = np.nonzero(std > limit)[0]
        if len(bad):
            P, stop = P[:bad[0]], "uncertain"
            cut_at = f"the prediction is too uncertain after it (posterior std > {limit:.3g})"
    if sc.get("truncate") and len(P) > int(sc["truncate"]):
        P, stop = P[: int(sc["truncate"])], "truncated"
        cut_at = f"truncate={sc['truncate']}"
    hold = world.desired[:2].copy()
    P = _blend(hold, prompt_last, P, sc["blend_samples"]) if len(P) else np.zeros((0, 2))
    knots = np.column_stack([np.vstack([hold, P]), np.zeros(len(P) + 1)])
    if cut_at:
        reason = (f"executed {len(P)} predicted samples and held ({cut_at})" if len(P)
                  else f"nothing to execute ({cut_at}); holding")
    if len(P) == 0:
        return Continuation(knots, stop, reason, 1, check_path(world, knots))
    reach = check_path(world, knots)
    if reach.ok:
        return Continuation(knots, stop, reason, len(knots), reach)
    if sc.get("infeasible", "prefix") == "refuse" or reach.feasible < 2:
        return Continuation(knots[:1], "refused", f"refused the continuation: it "
                            f"{reach.reason}; holding", len(knots), reach)
    n = reach.feasible
    return Continuation(knots[:n], reach.kind, f"continuation {reach.reason}: executed the "
                        f"feasible prefix ({n - 1} of {len(knots) - 1} samples) and held",
                        len(knots), reach)


@dataclass
class Plan:
    """A takeover decided at ``t_fire``: the continuation (None when nothing could be
    predicted), why not, and when the arm may start (after the computing time, in sim time).

    ``executable``: there is something to execute; ``prediction``: the model's output."""

    t_fire: float
    commit_at: float
    continuation: Continuation | None
    reason: str
    prediction: object = None
    extra: dict | None = None
    predict_ms: float = 0.0
    plan_ms: float = 0.0

    @property
    def executable(self) -> bool:
        return self.continuation is not None and self.continuation.samples > 0


def plan_takeover(world, predict, prompt: np.ndarray, sc: dict) -> Plan:
    """Predict (``predict(prompt)`` -> (prediction, extra dict); ``ValueError``: nothing
    recognisable), plan and check the continuation. Wall time spent is charged to the
    simulation: the arm may start at ``commit_at`` = now + that time, on the 1 ms grid."""
    t_fire = world.t
    w = time.perf_counter()
    try:
        pred, extra = predict(prompt)
    except ValueError as e:
        return Plan(t_fire, t_fire, None, f"no skill recognisable after {len(prompt)} prompt "
                    f"samples ({e}); holding")
    predict_s = time.perf_counter() - w
    cont = plan_continuation(world, pred, prompt[-1], sc)
    plan_s = time.perf_counter() - w - predict_s
    wait = math.ceil((predict_s + plan_s) / world.dt - 1e-9) * world.dt
    return Plan(t_fire, t_fire + wait, cont, cont.reason, pred, extra, predict_s * 1e3,
                plan_s * 1e3)


def execute(world, cont: Continuation, sc: dict) -> float:
    """Run the continuation (phase ``"auto"``); returns the tracking RMS in mm."""
    ref = PathReference(cont.knots, dt=sc["sample_dt"], ramp=sc["ramp"], t0=world.t)
    err = world.follow(ref, "auto", track=True)
    return float(np.sqrt(np.mean(err ** 2)) * 1e3) if len(err) else float("nan")
