"""The two takeover scenarios of the paper (§IV-B, §IV-C) on the simulated Panda.

* :func:`run_passive` — teleoperation lost: an operator streams velocities over a lossy,
  delayed channel that is cut part-way; a watchdog notices the silence, GeoGP predicts the
  rest of the skill from the measured path so far, and the arm completes it.
* :func:`run_active` — drag and release: the operator guides the compliant arm along the
  start of a skill and lets go; the release is detected, the skill classified from a
  library, and the arm completes it.

Both return a :class:`TakeoverResult` (metrics dict + everything needed for the picture).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .reference import PathReference
from .teleop import Channel, HandDrag, ReleaseDetector, TeleOperator, Watchdog
from .whiteboard import distance_to_polyline
from .world import World, WorldConfig

__all__ = ["TakeoverResult", "run_passive", "run_active", "similarity", "PASSIVE", "ACTIVE"]

#: Scenario defaults (the ``scenario`` config group overrides any of them).
PASSIVE = dict(
    name="passive", demo="treble_clef", demo_at=[-0.13, 0.0], draw_demo=True,
    intended=dict(scale=0.8, angle_deg=25.0, at=[0.13, 0.0]),
    operator=dict(gain=10.0, feedback=2.0, speed=1.0),
    channel=dict(latency=0.05, jitter=0.01, loss=0.05, seed=0),
    cut_fraction=0.4, watchdog_timeout=0.2, command_ttl=0.1, sample_dt=0.05,
    max_std=None, blend_samples=10, hold_time=1.0, ramp=0.3, truncate=None,
)
ACTIVE = dict(
    name="active", library={"alpha": [-0.2, 0.02], "s": [-0.06, 0.0]}, skill="s",
    draw_demo=False, intended=dict(scale=1.2, angle_deg=-15.0, at=[0.15, 0.0]),
    release_fraction=0.45, hand=dict(stiffness=400.0, damping=20.0, max_force=20.0, speed=1.0),
    release=dict(hold_force=1.0, release_force=0.3, dwell=0.03), release_timeout=1.0, sample_dt=0.05,
    max_std=None, blend_samples=10, hold_time=1.0, ramp=0.3, truncate=None,
)


@dataclass
class TakeoverResult:
    """Outcome of one scenario: ``metrics`` (JSON-ready) and the curves for the picture."""

    metrics: dict
    board: object
    ink: object
    demos: dict                 # name -> (T, 2) demonstration as placed on the board
    intended: np.ndarray        # (K, 2) the shape the operator was drawing
    prompt: np.ndarray          # (k, 2) measured prompt the prediction saw
    prediction: np.ndarray      # (H, 2) continuation sent (after clipping/blending), may be empty
    takeover_at: np.ndarray | None
    message: str = ""
    extra: dict = field(default_factory=dict)


def similarity(points, scale=1.0, angle_deg=0.0, at=(0.0, 0.0)) -> np.ndarray:
    """Rotate / scale ``points`` (T, 2) about their centroid and move the centroid to ``at``."""
    P = np.asarray(points, float)
    a = math.radians(angle_deg)
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    c = P.mean(axis=0)
    return (P - c) @ R.T * float(scale) + np.asarray(at, float)


def _merge(defaults: dict, cfg) -> dict:
    cfg = dict(cfg or {})
    unknown = sorted(set(cfg) - set(defaults))
    if unknown:
        raise ValueError(f"unknown scenario settings {unknown}")
    out = {}
    for k, v in defaults.items():
        if k in cfg and isinstance(v, dict) and cfg[k] is not None and k != "library":
            out[k] = {**v, **dict(cfg[k])}
        else:
            out[k] = cfg.get(k, v)
    return out


def _continuation(world: World, pred, prompt_last, sc: dict):
    """Knots (K, 3) for the autonomous path from the held pose into the prediction.

    Drops predicted samples already passed, truncates where the per-step posterior std
    exceeds the limit, blends the offset between the held pen and the prediction out over
    ``blend_samples``, clips to the board. Returns (knots, stop_reason, n_clipped)."""
    P = np.asarray(pred.positions, float)
    stop = str(pred.stop_reason)
    std = np.linalg.norm(np.asarray(pred.std, float), axis=1) if len(P) else np.zeros(0)
    limit = sc["max_std"] if sc["max_std"] is not None else pred.info.get("delta_sigma", np.inf)
    bad = np.nonzero(std > float(limit))[0]
    if len(bad):
        P, stop = P[:bad[0]], "uncertain"
    if sc.get("truncate"):
        P, stop = P[: int(sc["truncate"])], "truncated"
    hold = world.desired[:2].copy()
    if len(P) == 0:
        return np.array([[*hold, 0.0]]), stop, 0
    path = np.vstack([prompt_last, P])
    near = int(np.argmin(np.linalg.norm(path[: min(len(path), 12)] - hold, axis=1)))
    P = path[near + 1:] if near + 1 < len(path) else path[-1:]
    offset = hold - path[near]
    n = max(int(sc["blend_samples"]), 1)
    w = 1.0 - np.clip(np.arange(1, len(P) + 1) / n, 0.0, 1.0)
    w = w * w * (3 - 2 * w)
    P = P + offset * w[:, None]
    P, n_clip = world.board.clip(P)
    knots = np.vstack([hold, P])
    return np.column_stack([knots, np.zeros(len(knots))]), stop, n_clip


def _ink_error_mm(world: World, intended: np.ndarray) -> float:
    pts = world.ink.points("prompt", "auto")
    if len(pts) == 0:
        return float("nan")
    return float(distance_to_polyline(pts, intended).mean() * 1e3)


def _base_metrics(world: World, wall_total: float) -> dict:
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
    )


def _autonomous(world: World, knots, sc: dict):
    ref = PathReference(knots, dt=sc["sample_dt"], ramp=sc["ramp"], t0=world.t)
    err = world.follow(ref, "auto", track=True)
    return float(np.sqrt(np.mean(err ** 2)) * 1e3) if len(err) else float("nan")


def run_passive(scenario=None, sim=None, model=None, frame_hook=None) -> TakeoverResult:
    """Teleoperation lost → GeoGP completes the skill. See the module docstring.

    Args:
        scenario: overrides of :data:`PASSIVE` (dict / OmegaConf).
        sim: overrides of :class:`~p2a.sim.world.WorldConfig`.
        model: GeoGP preset name or field dict (default: the project default, "default").
        frame_hook: called with the world after every step (video capture).

    Example:
        >>> r = run_passive({"truncate": 5, "draw_demo": False, "cut_fraction": 0.3})  # doctest: +SKIP
        >>> sorted(r.metrics)[:3]                                                       # doctest: +SKIP
        ['clipped_targets', 'cut_time_s', 'demo']
    """
    from p2a import GeoGP
    from p2a.data import load_demo

    sc = _merge(PASSIVE, scenario)
    wall0 = time.perf_counter()
    demo = similarity(load_demo(sc["demo"]), at=sc["demo_at"])
    intended = similarity(demo, **sc["intended"])
    t_fit = time.perf_counter()
    gp = GeoGP.from_config("default" if model is None else model).fit(demo)
    fit_s = time.perf_counter() - t_fit
    world = World(WorldConfig.from_config(sim), frame_hook=frame_hook)
    clipped = 0
    try:
        start, n = world.board.clip(intended[:1])     # targets are clipped, never sent outside
        clipped += n
        if sc["draw_demo"]:
            knots, n = world.board.clip(demo)
            clipped += n
            world.place(knots[0])
            world.follow(PathReference(np.column_stack([knots, np.zeros(len(knots))]),
                                       dt=sc["sample_dt"], ramp=sc["ramp"], t0=world.t), "demo")
            world.travel(start[0])
        else:
            world.place(start[0])

        # ---------------------------------------------------------- teleoperation
        op = TeleOperator(intended, dt=sc["sample_dt"], **sc["operator"])
        t_start = world.t
        cut_time = t_start + sc["cut_fraction"] * op.duration
        ch = Channel(cut_time=cut_time, **sc["channel"])
        dog = Watchdog(sc["watchdog_timeout"])
        gain, ttl = op.gain, float(sc["command_ttl"])
        tick = max(int(round(sc["sample_dt"] / world.dt)), 1)
        seen: list[tuple[float, np.ndarray]] = []
        prompt: list[np.ndarray] = []
        cmd, last_seq = None, -1
        p_d = world.desired.copy()
        k = 0
        t_end = t_start + op.duration + 2 * sc["watchdog_timeout"] + 1.0
        rec_k = None   # the robot samples its path at 20 Hz from the first command's arrival
        while world.t < t_end:
            t = world.t
            if k % tick == 0:
                seen.append((t, world.pen_board()[:2]))
                delay = ch.latency  # the operator watches a video as delayed as the channel
                p_seen = next((p for (ts, p) in reversed(seen) if ts <= t - delay), seen[0][1])
                if t - t_start <= op.duration:
                    ch.send(t, op.command(t - t_start, p_seen, lag=2 * delay))
            for pkt in ch.receive(t):
                if pkt.seq > last_seq:
                    cmd, last_seq = pkt, pkt.seq
                dog.feed(t)
                if rec_k is None:
                    rec_k = k
            if (rec_k is not None and (k - rec_k) % tick == 0 and cmd is not None
                    and t - cmd.arrival <= ttl and world.board.touching(world.robot.pen_pose()[0])):
                prompt.append(world.measured_uv())
            nu = gain * cmd.nu if (cmd is not None and t - cmd.arrival <= ttl) else np.zeros(2)
            nxt = p_d[:2] + nu * world.dt
            if not world.board.in_workspace(nxt)[0]:
                clipped += 1
                nxt, _ = world.board.clip(nxt)
                nxt, nu = nxt[0], np.zeros(2)
            p_d = np.array([nxt[0], nxt[1], 0.0])
            world.step(p_d, np.array([nu[0], nu[1], 0.0]), phase="prompt")
            k += 1
            if dog.check(world.t):
                break
        prompt_arr = np.array(prompt) if prompt else np.zeros((0, 2))
        metrics = dict(scenario="passive", demo=sc["demo"], cut_time_s=cut_time,
                       prompt_samples=len(prompt_arr), model_fit_s=fit_s,
                       packets_sent=ch.sent, packets_dropped=ch.dropped)
        if dog.fired_at is None:
            return _finish(world, metrics, clipped, wall0, demo, intended, prompt_arr,
                           np.zeros((0, 2)), None, "operator finished; no takeover needed",
                           {"demo": demo})
        metrics["watchdog_delay_ms"] = (dog.fired_at - cut_time) * 1e3

        # ---------------------------------------------------------- takeover
        t_fire = world.t
        w = time.perf_counter()
        try:
            pred = gp.predict(prompt_arr)
        except ValueError as e:
            world.hold(sc["hold_time"], "auto")
            msg = (f"channel lost after {len(prompt_arr)} prompt samples: no skill recognisable "
                   f"yet ({e}); holding position")
            metrics.update(takeover_latency_ms=None, tracking_rms_mm=None)
            return _finish(world, metrics, clipped, wall0, demo, intended, prompt_arr,
                           np.zeros((0, 2)), world.desired[:2], msg, {"demo": demo},
                           stop="hold: channel lost before a skill was recognisable")
        predict_s = time.perf_counter() - w
        knots, stop, n_clip = _continuation(world, pred, prompt_arr[-1], sc)
        clipped += n_clip
        world.hold(math.ceil(predict_s / world.dt) * world.dt, "auto")  # holds while predicting
        t_first = world.t
        metrics.update(takeover_latency_ms=(t_first - t_fire) * 1e3, predict_ms=predict_s * 1e3,
                       prediction_stop_reason=str(pred.stop_reason),
                       prediction_samples=int(len(pred.positions)),
                       scale=float(pred.transform.scale),
                       angle_deg=float(np.degrees(pred.transform.angle)))
        metrics["tracking_rms_mm"] = _autonomous(world, knots, sc)
        return _finish(world, metrics, clipped, wall0, demo, intended, prompt_arr, knots[:, :2],
                       knots[0, :2], "", {"demo": demo}, stop=stop)
    finally:
        world.close()


def run_active(scenario=None, sim=None, model=None, frame_hook=None) -> TakeoverResult:
    """Drag and release → classify the skill → complete it. See the module docstring.

    Args:
        scenario: overrides of :data:`ACTIVE`.
        sim, model, frame_hook: as for :func:`run_passive`.
    """
    from p2a import SkillLibrary
    from p2a.data import load_demo

    sc = _merge(ACTIVE, scenario)
    wall0 = time.perf_counter()
    demos = {name: similarity(load_demo(name), at=at) for name, at in dict(sc["library"]).items()}
    if sc["skill"] not in demos:
        raise ValueError(f"skill {sc['skill']!r} is not in the library {sorted(demos)}")
    t_fit = time.perf_counter()
    lib = SkillLibrary(model=model)
    for name, d in demos.items():
        lib.add(name, d)
    fit_s = time.perf_counter() - t_fit
    intended = similarity(demos[sc["skill"]], **sc["intended"])
    world = World(WorldConfig.from_config(sim), frame_hook=frame_hook)
    try:
        start, clipped = world.board.clip(intended[:1])
        world.place(start[0])
        hand_cfg = dict(sc["hand"])
        hand_speed = hand_cfg.pop("speed", 1.0)
        duration = (len(intended) - 1) * sc["sample_dt"] / hand_speed
        release_time = world.t + sc["release_fraction"] * duration
        hand = HandDrag(intended, dt=sc["sample_dt"], release_time=release_time - world.t,
                        speed=hand_speed, **hand_cfg)
        det = ReleaseDetector(dt=world.dt, **sc["release"])
        world.set_compliant(True)
        t_start = world.t
        tick = max(int(round(sc["sample_dt"] / world.dt)), 1)
        prompt, k = [], 0
        axes = world.board.R[:, :2]
        while world.t < release_time + sc["release_timeout"]:
            t = world.t
            pen = world.pen_board()
            m = world.last_model
            v_uv = (axes.T @ (m.J[:3] @ m.dq)) if m is not None else np.zeros(2)
            f = hand.force(t - t_start, pen[:2], v_uv)
            if k % tick == 0 and det.held and world.board.touching(world.robot.pen_pose()[0]):
                prompt.append(world.measured_uv())
            p_d = np.array([pen[0], pen[1], 0.0])   # no stiffness in u, v: p_d follows the pen
            m = world.step(p_d, phase="prompt", push_uv=f)
            k += 1
            if det.update(world.t, m.M, m.J, m.h, m.dq, world.last_tau, axes):
                break
        world.set_compliant(False)
        prompt_arr = np.array(prompt) if prompt else np.zeros((0, 2))
        metrics = dict(scenario="active", skill_true=sc["skill"], prompt_samples=len(prompt_arr),
                       model_fit_s=fit_s, release_time_s=release_time)
        if det.released_at is None:
            world.hold(sc["hold_time"], "auto")
            return _finish(world, metrics, clipped, wall0, demos, intended, prompt_arr,
                           np.zeros((0, 2)), None, "release not detected; holding position",
                           {}, stop="hold: release not detected")
        metrics["release_detection_ms"] = (det.released_at - release_time) * 1e3
        world.desired = world.pen_board() * [1, 1, 0]      # hold where the operator left it
        t_rel = world.t
        w = time.perf_counter()
        try:
            c = lib.classify(prompt_arr)
            if c.ambiguous:
                raise ValueError(f"ambiguous between skills {c.probabilities}")
            pred = lib[c.skill].predict(prompt_arr)
        except ValueError as e:
            world.hold(sc["hold_time"], "auto")
            msg = (f"released after {len(prompt_arr)} prompt samples: no skill recognisable "
                   f"yet ({e}); holding position")
            return _finish(world, metrics, clipped, wall0, demos, intended, prompt_arr,
                           np.zeros((0, 2)), world.desired[:2], msg, {},
                           stop="hold: no skill recognisable")
        predict_s = time.perf_counter() - w
        knots, stop, n_clip = _continuation(world, pred, prompt_arr[-1], sc)
        clipped += n_clip
        world.hold(math.ceil(predict_s / world.dt) * world.dt, "auto")
        metrics.update(skill=c.skill, probabilities={k_: float(v) for k_, v in
                                                     c.probabilities.items()},
                       scores={k_: float(v) for k_, v in c.scores.items()},
                       ambiguous=bool(c.ambiguous),
                       takeover_latency_ms=(world.t - t_rel) * 1e3, predict_ms=predict_s * 1e3,
                       prediction_stop_reason=str(pred.stop_reason),
                       prediction_samples=int(len(pred.positions)))
        metrics["tracking_rms_mm"] = _autonomous(world, knots, sc)
        return _finish(world, metrics, clipped, wall0, demos, intended, prompt_arr, knots[:, :2],
                       knots[0, :2], "", {}, stop=stop)
    finally:
        world.close()


def _finish(world, metrics, clipped, wall0, demos, intended, prompt, prediction, takeover_at,
            message, extra, stop=None) -> TakeoverResult:
    metrics.update(_base_metrics(world, time.perf_counter() - wall0))
    metrics.update(ink_error_mm=_ink_error_mm(world, intended), clipped_targets=int(clipped),
                   stop_reason=stop if stop is not None else message,
                   ink_points=int(len(world.ink.points("prompt", "auto"))))
    metrics.setdefault("takeover_latency_ms", None)
    metrics.setdefault("tracking_rms_mm", None)
    if message:
        metrics["message"] = message
    if not isinstance(demos, dict):
        demos = {"demo": demos}
    return TakeoverResult(metrics=metrics, board=world.board, ink=world.ink, demos=demos,
                          intended=intended, prompt=prompt, prediction=prediction,
                          takeover_at=None if takeover_at is None else np.asarray(takeover_at),
                          message=message, extra=extra)
