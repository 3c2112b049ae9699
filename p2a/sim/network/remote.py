"""The teleoperated part of a remote takeover, passive (on the board) or spatial (in the air):
the operator's commands streamed over the lossy channel, the pen moved by them, the prompt
measured, and the takeover planned once the watchdog finds the link lost.

The two scenarios differ only in how a prompt sample is taken and how a command moves the
pen, which they pass in (``sample``, ``move``); everything else is this one loop.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from p2a.sim.network.link import Channel, Watchdog
from p2a.sim.network.teleop import RemoteLink, TeleOperator
from p2a.sim.takeover.continuation import plan_takeover

__all__ = ["Teleoperation", "teleoperate"]


@dataclass
class Teleoperation:
    """What the teleoperated part of a run left: the measured prompt (k, d), the takeover
    plan (None: the watchdog never fired, or the operator came back), whether the arm
    committed to it, the link with its channel and watchdog, the cut time (None: never
    cut) and the control steps in which ``move`` held the pen back.

    Example:
        >>> t = Teleoperation(np.zeros((0, 2)), None, False, None, None, None, None, 0)
        >>> t.prompt.shape, t.committed
        ((0, 2), False)
    """

    prompt: np.ndarray
    plan: object
    committed: bool
    link: RemoteLink
    channel: Channel
    watchdog: Watchdog
    cut: float | None
    blocked: int


def teleoperate(world, sc: dict, intended: np.ndarray, predict: Callable, *,
                sample: Callable, move: Callable, done_time: float | None = None,
                prompt_of: Callable | None = None,
                cut_time_fraction: float | None = None) -> Teleoperation:
    """Stream the operator tracing ``intended`` (K, d) until the operator finishes, the arm
    commits to a takeover, the watchdog's plan has nothing to do, or the reflex stops the arm.

    ``sample(world, link, k, t, tick)`` returns the prompt sample (d,) measured at control
    step ``k`` or None; ``move(world, p_d, nu)`` returns the next desired pen position (3,),
    its velocity (3,) and whether the pen was held back; ``predict`` is what
    :func:`~p2a.sim.takeover.continuation.plan_takeover` calls. ``done_time``: how long the operator
    sends "finished" after the drawing (None: from then on). ``prompt_of()``: the prompt so
    far, where ``sample`` keeps it itself (a drawing of several strokes; None: the samples
    it returned, (k, d)). The link is cut after ``cut_time_fraction`` of the drawing time
    (None: ``sc["cut_fraction"]``; with that None too, never).
    """
    dim = intended.shape[1]
    op = TeleOperator(intended, dt=sc["sample_dt"], **sc["operator"])
    t_start = world.t
    cut = _cut_time(sc, op, t_start, cut_time_fraction)
    ch = Channel(cut_time=cut, **sc["channel"])
    dog = Watchdog(**sc["watchdog"])
    dog.arm(t_start)
    link = RemoteLink(op, ch, dog, t_start, float(sc["command_ttl"]), done_time)
    tick = max(int(round(sc["sample_dt"] / world.dt)), 1)
    prompt: list[np.ndarray] = []
    prompt_of = prompt_of or (lambda: np.array(prompt).reshape(-1, dim))
    blocked = k = 0
    committed = False
    plan = None
    p_d = world.desired.copy()
    t_end = (t_start + op.duration + (done_time or 0.0) + dog.connect_timeout + dog.max_timeout
             + sc["hold_time"] + 1.0)
    while world.t < t_end:
        t = world.t
        if k % tick == 0:
            link.send(t, world.pen_board()[:dim])
        if link.receive(t, k):
            plan = None
        if link.finished:
            break
        s = sample(world, link, k, t, tick)
        if s is not None:
            prompt.append(s)
        p_d, v_d, held = move(world, p_d, link.velocity(t))
        blocked += held
        world.step(p_d, v_d, phase="prompt")
        k += 1
        if world.stopped:
            break
        if dog.fired_at is None:
            if dog.check(world.t):
                plan = plan_takeover(world, predict, prompt_of(), sc)
        elif plan is not None and plan.executable and world.t >= plan.commit_at - 1e-9:
            committed = True
            break
        elif plan is not None and world.t >= max(plan.commit_at, plan.t_fire + sc["hold_time"]):
            break                                   # nothing to do and nobody came back
    return Teleoperation(prompt_of(), plan, committed, link, ch, dog, cut, blocked)


def _cut_time(sc: dict, op: TeleOperator, t_start: float, fraction: float | None):
    """When the link is cut: after ``fraction`` of the drawing time (None:
    ``sc["cut_fraction"]``; with that None too, never)."""
    f = sc["cut_fraction"] if fraction is None else fraction
    return None if f is None else t_start + f * op.duration
