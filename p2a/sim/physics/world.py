"""The assembled world: physics, Panda, whiteboard, controller, ink and the 1 kHz loop."""

from __future__ import annotations

import math
import time

import numpy as np

from p2a.sim.physics.controller import TaskSpaceImpedance
from p2a.sim.physics.panda import Panda
from p2a.sim.physics.pybullet_adapter import PyBullet
from p2a.sim.physics.reference import PathReference
from p2a.sim.physics.whiteboard import Ink, Whiteboard
from p2a.sim.physics.world_config import WorldConfig

__all__ = ["World", "WorldConfig", "INK_COLOURS"]

#: Colours per ink phase (RGB 0..1), shared by the GUI lines and the pictures ("lift": ink
#: laid while the robot's pen should be up, travelling between strokes).
INK_COLOURS = {"demo": (0.1, 0.6, 0.2), "prompt": (0.1, 0.3, 0.9), "auto": (0.85, 0.1, 0.1),
               "travel": (0.5, 0.5, 0.5), "lift": (0.8, 0.0, 0.8)}


class World:
    """Everything that steps: one call of :meth:`step` is one 1 kHz control + physics step.

    Desired pen positions are given in board coordinates (u, v, h); the controller works in
    the world. Time spent stepping is measured (``wall``, ``cpu``) for the real-time factor.

    Example:
        >>> w = World(WorldConfig())
        >>> w.place([0.0, 0.0])                  # pen on the board centre, settled
        >>> w.step([0.0, 0.0, 0.0], phase="prompt") is not None
        True
        >>> w.close()
    """

    def __init__(self, cfg: WorldConfig | dict | None = None, frame_hook=None) -> None:
        cfg = cfg if isinstance(cfg, WorldConfig) else WorldConfig.from_config(cfg)
        self.cfg = cfg
        if cfg.threads:
            import torch
            torch.set_num_threads(int(cfg.threads))  # process-wide; see WorldConfig.threads
        self.sim = PyBullet(gui=cfg.gui, dt=cfg.dt)
        self.board = Whiteboard(self.sim, **cfg.board)
        self.robot = Panda(self.sim, pen_visual=bool(cfg.gui or frame_hook), **cfg.robot)
        c = dict(cfg.controller)
        self.ctrl = TaskSpaceImpedance(q0=self.robot.q_home, **c)
        self.stiff = (np.array(c.get("K", self.ctrl.K.numpy())), np.array(c.get("D", self.ctrl.D.numpy())))
        self.ink = Ink(self.board, cfg.ink_spacing, self.sim, INK_COLOURS)
        self.R_d = self.board.pen_orientation
        self.dt = cfg.dt
        self.t = 0.0
        self.steps = 0
        self.wall = 0.0
        self.cpu = 0.0
        self.frame_hook = frame_hook
        self.last_model = None
        self.last_tau = np.zeros(7)
        self.desired = np.zeros(3)         # last desired pen position, board frame
        self.max_command_step = 0.0        # largest jump of the desired path in one step, m
        self._track = None                 # list of (desired, actual) while tracking
        self.reflex: dict | None = None    # set when sustained saturation stopped the arm
        self._saturated_for = 0.0          # s of consecutive saturated steps

    # ------------------------------------------------------------------ basics
    def close(self) -> None:
        self.robot.close()
        self.sim.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def pen_board(self) -> np.ndarray:
        """True pen tip in board coordinates (u, v, h)."""
        return self.board.to_board(self.robot.pen_pose()[0])

    def measured_uv(self) -> np.ndarray:
        """Measured pen position on the board Π T(q + ω_q): (u, v)."""
        return self.board.to_board(self.robot.measured_pen_position())[:2]

    def set_compliant(self, on: bool) -> None:
        """Switch between the stiff drawing gains and the compliant (hand-guiding) gains."""
        if on:
            self.ctrl.set_gains(self.cfg.compliant["K"], self.cfg.compliant["D"])
        else:
            self.ctrl.set_gains(*self.stiff)

    def start_tracking(self) -> None:
        self._track = []

    def stop_tracking(self) -> np.ndarray:
        """Pen-tip tracking errors (n,) in m collected since :meth:`start_tracking`."""
        e = np.array(self._track or [])
        self._track = None
        return e

    # ------------------------------------------------------------------ one step
    def step(self, p_b, v_b=None, a_b=None, phase: str = "travel", push_uv=None,
             world_targets=None):
        """One control step to the desired pen position ``p_b`` (3,) in the board frame
        (velocity / acceleration likewise); ``push_uv`` (2,) is a hand's planar force on the
        pen (N, board axes); ``world_targets`` = the same three already mapped to the world.
        Returns the model read at the step's start."""
        w0, c0 = time.perf_counter(), time.process_time()
        b = self.board
        p_b = np.asarray(p_b, dtype=float)
        if world_targets is not None:
            p_w, v_w, a_w = world_targets
        else:
            p_w = b.centre + b.R @ p_b
            v_w = None if v_b is None else b.R @ v_b
            a_w = None if a_b is None else b.R @ a_b
        m = self.robot.model()
        if self.reflex is None:
            tau = self.ctrl.torque(m, p_w, self.R_d, v_w, a_w)
            self._watch_saturation(phase)
        else:
            tau = self._brake(m)
        self.robot.apply(tau)
        if push_uv is not None:
            self.robot.push_pen(b.R[:, :2] @ np.asarray(push_uv, float))
        self.sim.step()
        self.ink.record(m.p, phase)
        if self._track is not None:
            e = m.p - p_w
            self._track.append(math.sqrt(float(e @ e)))
        if phase != "travel" and self.steps > 0 and p_b is not self.desired:
            d = p_b - self.desired
            d = math.sqrt(float(d @ d))
            if d > self.max_command_step:
                self.max_command_step = d
        self.desired = p_b
        self.last_model, self.last_tau = m, tau
        self.t += self.dt
        self.steps += 1
        self.wall += time.perf_counter() - w0
        self.cpu += time.process_time() - c0
        if self.frame_hook is not None:
            self.frame_hook(self)
        if self.cfg.gui and self.cfg.realtime:
            time.sleep(self.dt)
        return m

    def _watch_saturation(self, phase: str) -> None:
        if not self.ctrl.last_saturated:
            self._saturated_for = 0.0
            return
        self._saturated_for += self.dt
        limit = float(self.cfg.safety["saturation_ms"]) * 1e-3
        if self._saturated_for > limit + 1e-12:
            self.reflex = dict(t=self.t, phase=phase, saturated_ms=self._saturated_for * 1e3,
                               joint=int(self.ctrl.last_joint) + 1,
                               torque_ratio=float(self.ctrl.last_ratio))

    def _brake(self, m) -> np.ndarray:
        """Joint-space braking: q̈ = −q̇ / stop_time with gravity and Coriolis compensated."""
        tau = m.h - m.M @ m.dq / float(self.cfg.safety["stop_time"])
        return np.clip(tau, -self.robot.torque_limits, self.robot.torque_limits)

    @property
    def stopped(self) -> bool:
        """Whether a safety reflex has stopped the arm (it then ignores desired poses)."""
        return self.reflex is not None

    def hold(self, duration: float, phase: str = "travel") -> None:
        """Keep the last desired pen position for ``duration`` seconds."""
        p = self.desired.copy()
        pw = self.board.centre + self.board.R @ p
        for _ in range(int(round(duration / self.dt))):
            self.step(p, phase=phase, world_targets=(pw, None, None))

    # ------------------------------------------------------------------ paths
    def follow(self, ref: PathReference, phase: str, settle: float | None = None,
               track: bool = False, segment_phases=None) -> np.ndarray:
        """Run a board-frame (u, v, h) reference from now to its end plus ``settle`` s.

        ``segment_phases`` (K − 1,) names the ink phase of each knot-to-knot segment of
        ``ref`` (e.g. pen down / pen up); each step takes the phase of the segment it is in,
        the settling hold that of the last one. Returns the tracking errors (n,) in m when
        ``track``, else an empty array."""
        settle = self.cfg.settle if settle is None else settle
        n = int(round((ref.end_time - self.t) / self.dt)) + 1
        times = self.t + self.dt * np.arange(max(n, 0))
        if track:
            self.start_tracking()
        if len(times):
            P, V, A = ref.sample(times)
            b = self.board
            Pw, Vw, Aw = b.centre + P @ b.R.T, V @ b.R.T, A @ b.R.T
            phases = _step_phases(ref, times, phase, segment_phases)
            for k in range(len(times)):
                self.step(P[k], phase=phases[k], world_targets=(Pw[k], Vw[k], Aw[k]))
                if self.reflex is not None:
                    break
        if segment_phases is not None and len(segment_phases):
            phase = segment_phases[-1]
        self.hold(settle, phase)
        return self.stop_tracking() if track else np.zeros(0)

    def place(self, uv, height: float = 0.0) -> None:
        """Teleport the arm (inverse kinematics) so the pen tip is at board ``uv`` (2,),
        then hold for ``settle`` seconds."""
        p = self.board.to_world([[uv[0], uv[1], height]])[0]
        q = self.robot.inverse_kinematics(p, self.R_d)
        self.robot.reset(q)
        self.desired = np.array([uv[0], uv[1], height], float)
        self.hold(self.cfg.settle)

    def travel(self, uv, phase: str = "travel") -> None:
        """Lift the pen, move above board point ``uv`` (2,), put it down (all in the board)."""
        lift, speed = float(self.cfg.travel["lift"]), float(self.cfg.travel["speed"])
        a = self.desired.copy()
        b = np.array([uv[0], uv[1], 0.0])
        pts = [a, a + [0, 0, lift], b + [0, 0, lift], b]
        knots = [pts[0]]
        for p0, p1 in zip(pts[:-1], pts[1:]):
            n = max(2, int(np.ceil(np.linalg.norm(p1 - p0) / (speed * 0.05))))
            knots += list(p0 + (p1 - p0) * (np.arange(1, n + 1)[:, None] / n))
        ref = PathReference(np.array(knots), dt=0.05, ramp=0.3, t0=self.t)
        self.follow(ref, phase)


def _step_phases(ref: PathReference, times, phase: str, segment_phases) -> list:
    """The ink phase of each step at ``times``: ``phase``, or the phase of the reference's
    segment it is in (``segment_phases`` (K − 1,))."""
    if segment_phases is None:
        return [phase] * len(times)
    names = list(segment_phases)
    if len(names) != ref.U:
        raise ValueError(f"segment_phases needs {ref.U} entries (one per segment), got {len(names)}")
    seg = np.minimum(np.floor(ref.progress(times) + 1e-9).astype(int), ref.U - 1)
    return [names[i] for i in seg]
