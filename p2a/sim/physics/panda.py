"""The Franka Panda with a pen: state, dynamic model and torque interface (NumPy)."""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass

import numpy as np

from p2a.sim.physics.pybullet_adapter import PyBullet

__all__ = ["Panda", "RobotModel", "PANDA_TORQUE_LIMITS"]

#: Joint torque limits of the Panda arm, N·m (the URDF's ``effort``; Franka's datasheet).
PANDA_TORQUE_LIMITS = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])


@dataclass
class RobotModel:
    """One snapshot of the arm's state and dynamic model (all NumPy float64).

    Attributes:
        q, dq: arm joint positions / velocities, (7,).
        M: arm inertia matrix with the fingers locked, (7, 7).
        J: pen-tip geometric Jacobian [linear; angular], (6, 7).
        Jdot_dq: J̇ q̇ at the last evaluation of J: J̇ the finite difference between the last
            two evaluations, q̇ then, (6,).
        h: C(q, q̇) q̇ + g(q) from inverse dynamics at zero acceleration, (7,).
        p: pen-tip position in the world, (3,).
        R: pen (= hand) orientation in the world, (3, 3); its z axis points along the pen.

    ``q, dq, h, p, R`` are read every step. ``M``, ``J`` and ``Jdot_dq`` are evaluated
    at most every ``model_every`` steps (see :class:`Panda`); snapshots between two
    evaluations share the very same ``M`` and ``J`` arrays, which is how the controller knows
    it may reuse what it derived from them.
    """

    q: np.ndarray
    dq: np.ndarray
    M: np.ndarray
    J: np.ndarray
    Jdot_dq: np.ndarray
    h: np.ndarray
    p: np.ndarray
    R: np.ndarray


class Panda:
    """Franka Panda (``franka_panda/panda.urdf``), fixed base, pure torque control, with a pen.

    The pen is a rigid tip ``pen_offset`` metres along the hand's z axis (out of the
    fingers). It never collides (contact with the board is defined geometrically by
    :class:`~p2a.sim.physics.whiteboard.Whiteboard`); with ``pen_visual`` a thin cylinder shows it.
    The fingers are not part of the task controller: :meth:`apply` holds them with their
    own gravity/Coriolis compensation plus a stiff PD, so the hand does not drift.

    Args:
        sim: the physics adapter.
        base_position: robot base in the world, (3,).
        pen_offset: hand frame → pen tip distance along the hand z axis, m.
        q_home: arm posture used by :meth:`reset`, (7,).
        finger_width: finger joint position to hold, m.
        joint_noise: bound b of the joint-measurement noise ω_q ~ U(-b, b), rad.
        seed: noise seed.
        model_every: evaluate the mass matrix and the Jacobian every this many calls of
            :meth:`model` (control steps) and reuse them in between; 1 (default) evaluates
            them every step. They change with q only: at drawing speeds the joints move a few
            mrad in 10 ms. The world's default (``WorldConfig.robot``) is 50 with a
            ``model_tolerance`` of 2 mrad.
        model_tolerance: evaluate them earlier when any joint has moved more than this (rad)
            since the last evaluation; 0 turns the test off.

    Example:
        >>> from p2a.sim import PyBullet, Panda
        >>> sim = PyBullet()
        >>> robot = Panda(sim)
        >>> m = robot.model()
        >>> m.M.shape, m.J.shape
        ((7, 7), (6, 7))
        >>> robot.apply(m.h)            # gravity compensation for one step
        >>> sim.step()
        >>> sim.close()
    """

    ARM_JOINTS = (0, 1, 2, 3, 4, 5, 6)
    FINGER_JOINTS = (9, 10)
    HAND_LINK = 8
    Q_HOME = np.array([0.0, -0.25, 0.0, -2.2, 0.0, 1.95, np.pi / 4])

    def __init__(self, sim: PyBullet, base_position=(0.0, 0.0, 0.0), pen_offset: float = 0.16,
                 q_home=None, finger_width: float = 0.01, finger_gains=(400.0, 4.0),
                 joint_noise: float = 0.0, seed: int = 0, pen_visual: bool = False,
                 model_every: int = 1, model_tolerance: float = 0.0) -> None:
        if int(model_every) != model_every or model_every < 1:
            raise ValueError(f"model_every must be an integer >= 1, got {model_every!r}")
        if not model_tolerance >= 0:
            raise ValueError(f"model_tolerance must be >= 0 rad, got {model_tolerance!r}")
        self.model_every = int(model_every)
        self.model_tolerance = float(model_tolerance)
        #: how many times :meth:`model` evaluated M and J (the rest reused them)
        self.model_evaluations = 0
        self.sim = sim
        self.dt = sim.dt
        self.base_position = np.asarray(base_position, float)
        self.body = sim.load_urdf("franka_panda/panda.urdf", base_position=self.base_position)
        sim.disable_collisions(self.body)
        sim.set_link_damping(self.body, 0.0, 0.0)
        self.joints = list(self.ARM_JOINTS + self.FINGER_JOINTS)
        sim.disable_motors(self.body, self.joints)
        self.torque_limits = PANDA_TORQUE_LIMITS.copy()
        info = sim.joint_info(self.body)
        #: arm joint position limits (7, 2) [lower, upper], rad (the URDF's)
        self.joint_limits = np.array([[info[j]["lower"], info[j]["upper"]]
                                      for j in self.ARM_JOINTS])
        self.finger_limit = 20.0
        self.pen_offset = float(pen_offset)
        self.q_home = self.Q_HOME.copy() if q_home is None else np.asarray(q_home, float)
        self.finger_width = float(finger_width)
        self.finger_gains = tuple(float(g) for g in finger_gains)
        self.joint_noise = float(joint_noise)
        self._rng = np.random.default_rng(seed)
        # PyBullet's Jacobian point: offset from the URDF link origin, in the axes of the
        # link's inertial frame (checked against link velocities in tests/sim).
        _, R_i = sim.link_inertial_offset(self.body, self.HAND_LINK)
        self._tip_link = np.array([0.0, 0.0, self.pen_offset])
        self._tip_local = R_i.T @ self._tip_link
        self._zeros9 = [0.0] * 9
        # the last evaluated M, J, J̇q̇ and the joints they were evaluated at; J None: evaluate
        # them at the next call
        self._M = self._J = self._Jdot_dq = self._q_eval = None
        self._since = 0                           # model() calls since the last evaluation
        self._fingers = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))   # (h, q, q̇) of each finger joint
        self._twin: PyBullet | None = None
        self._twin_body = -1
        self._pen_vis = sim.create_cylinder(0.004, 0.08) if pen_visual else None
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self, q=None) -> None:
        """Teleport the arm to ``q`` (7,) (default ``q_home``) at rest, fingers at ``finger_width``."""
        q = self.q_home if q is None else np.asarray(q, float)
        full = np.concatenate([q, [self.finger_width] * 2])
        self.sim.reset_joints(self.body, self.joints, full)
        self._J = None
        self._since = 0

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Arm joint positions and velocities, each (7,)."""
        q, dq = self.sim.joint_states(self.body, self.joints)
        return q[:7], dq[:7]

    def model(self) -> RobotModel:
        """Read the state and the pen pose, and evaluate h, J̇q̇ and (when due) M and J; one
        call per control step."""
        sim, b = self.sim, self.body
        q9, dq9 = sim.joint_states_lists(b, self.joints)
        h = sim.inverse_dynamics(b, q9, dq9, self._zeros9)
        p, R = sim.link_frame(b, self.HAND_LINK, self._tip_link)
        self._since += 1
        if (self._J is None or self._since >= self.model_every
                or (self.model_tolerance > 0   # seven floats: map in C beats NumPy calls here
                    and max(map(abs, map(operator.sub, q9, self._q_eval))) > self.model_tolerance)):
            self._evaluate_model(q9, dq9)
        self._fingers = tuple(zip(h[7:], q9[7:], dq9[7:]))
        qdh = np.array(q9[:7] + dq9[:7] + list(h[:7]))   # one array, three views of it
        return RobotModel(q=qdh[:7], dq=qdh[7:14], M=self._M, J=self._J, Jdot_dq=self._Jdot_dq,
                          h=qdh[14:], p=p, R=R)

    def _evaluate_model(self, q9, dq9) -> None:
        sim, b = self.sim, self.body
        J = sim.jacobian(b, self.HAND_LINK, self._tip_local, q9)[:, :7]
        # J̇q̇ from the last two evaluations of J, self._since steps apart; held until the next
        self._Jdot_dq = (np.zeros(6) if self._J is None else
                         ((J - self._J) @ np.array(dq9[:7])) * (1.0 / (self.dt * self._since)))
        self._M = sim.mass_matrix(b, q9)[:7, :7]
        self._J = J
        self._q_eval = q9[:7]
        self._since = 0
        self.model_evaluations += 1

    def pen_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """True pen-tip position (3,) and orientation (3, 3) in the world."""
        return self.sim.link_frame(self.body, self.HAND_LINK, self._tip_link)

    def update_pen_visual(self) -> None:
        """Move the optional pen cylinder to the hand (for GUI / camera frames)."""
        if self._pen_vis is not None:
            p, R = self.pen_pose()
            self.sim.set_base_pose(self._pen_vis, p - R[:, 2] * 0.04, R)

    # ------------------------------------------------------------------ actuation
    def saturate(self, tau) -> tuple[np.ndarray, bool]:
        """Clip arm torques (7,) to the Panda limits; returns (clipped, whether any clipped)."""
        tau = np.asarray(tau, float)
        out = np.clip(tau, -self.torque_limits, self.torque_limits)
        return out, bool(np.any(out != tau))

    def apply(self, tau_arm) -> None:
        """Send arm torques (7,) (clipped to the limits) plus the finger-holding torques."""
        fl, w = self.finger_limit, self.finger_width
        kp, kd = self.finger_gains
        # nine scalars each step: Python floats, not array operations (cheaper at 1 kHz)
        arm = tau_arm.tolist() if isinstance(tau_arm, np.ndarray) else [float(t) for t in tau_arm]
        # comparisons, no calls; a NaN passes through (as np.clip would pass it)
        tau = [t if -lim <= t <= lim else (lim if t > lim else (-lim if t < -lim else t))
               for t, lim in zip(arm, self.torque_limits.tolist())]
        tau += [min(max(h - kp * (q - w) - kd * v, -fl), fl) for h, q, v in self._fingers]
        self.sim.set_torques(self.body, self.joints, tau)

    def push_pen(self, force) -> None:
        """An external world-frame force (3,) N on the pen tip for the next step (a hand)."""
        p, _ = self.pen_pose()
        self.sim.apply_external_force(self.body, self.HAND_LINK, force, p)

    # ------------------------------------------------------------------ kinematics
    def _twin_sim(self) -> PyBullet:
        if self._twin is None:  # a kinematic copy in its own (never stepped) world
            self._twin = PyBullet(gui=False, dt=self.dt)
            self._twin_body = self._twin.load_urdf("franka_panda/panda.urdf",
                                                   base_position=self.base_position)
        return self._twin

    def forward_kinematics(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Pen-tip position (3,) and orientation (3, 3) for arm joints ``q`` (7,)."""
        twin = self._twin_sim()
        full = np.concatenate([np.asarray(q, float), [self.finger_width] * 2])
        twin.reset_joints(self._twin_body, self.joints, full)
        p_h, R = twin.link_frame(self._twin_body, self.HAND_LINK)
        return p_h + R @ self._tip_link, R

    def measured_pen_position(self) -> np.ndarray:
        """T(q + ω_q): pen tip from noisy joint readings, |ω_q| ≤ ``joint_noise`` (3,)."""
        q, _ = self.state()
        if self.joint_noise > 0:
            q = q + self._rng.uniform(-self.joint_noise, self.joint_noise, size=7)
        return self.forward_kinematics(q)[0]

    def inverse_kinematics(self, p_tip, R) -> np.ndarray:
        """Arm joints (7,) putting the pen tip at ``p_tip`` (3,) with orientation ``R`` (3, 3)."""
        twin = self._twin_sim()
        p_hand = np.asarray(p_tip, float) - np.asarray(R) @ self._tip_link
        rest = np.concatenate([self.q_home, [self.finger_width] * 2])
        q = rest.copy()
        for _ in range(5):  # IK seeded from the twin's current posture, refined a few times
            twin.reset_joints(self._twin_body, self.joints, q)
            q = twin.inverse_kinematics(self._twin_body, self.HAND_LINK, p_hand, R, rest=rest)
        return q[:7]

    def ik_path(self, points, R, q_start=None, iterations: int = 40, tolerance: float = 1e-6,
                damping: float = 1e-3, max_step: float = 0.2):
        """Joints along a pen-tip path: damped least squares on the kinematic twin.

        Each point (K, 3) is solved from the previous solution (from ``q_start``, default the
        arm's current joints), so the joints follow one continuous branch as the arm would.
        Returns joints (K, 7), the residual (K,) — position error (m) plus orientation error
        (rad, |sin| of the angle) left after at most ``iterations`` steps — and the smallest
        singular value of the pen-tip Jacobian (K,) at the solution (near 0: a singularity,
        where the task-space inertia and so the torques blow up).
        """
        twin = self._twin_sim()
        body = self._twin_body
        R = np.asarray(R, float)
        q = (self.state()[0] if q_start is None else np.asarray(q_start, float)).copy()
        fingers = [self.finger_width] * 2
        P = np.atleast_2d(np.asarray(points, float))
        Q, res, sigma = np.empty((len(P), 7)), np.empty(len(P)), np.empty(len(P))
        lam2 = damping * damping * np.eye(6)
        q_before = q
        for k, p in enumerate(P):
            # seeded by extrapolating the last two solutions: the knots are close and evenly
            # spaced, so this starts about one damped step nearer the answer
            q, q_before = q + (q - q_before), q
            for _ in range(iterations):
                q9 = list(q) + fingers
                twin.reset_joints(body, self.joints, q9)
                p_h, R_h = twin.link_frame(body, self.HAND_LINK)
                A = R @ R_h.T         # rotation taking the hand to the goal: its axis·sin
                e = np.concatenate([p - (p_h + R_h @ self._tip_link),
                                    0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0],
                                                    A[1, 0] - A[0, 1]])])
                err = math.sqrt(float(e @ e))
                J = twin.jacobian(body, self.HAND_LINK, self._tip_local, q9)[:, :7]
                if err < tolerance:   # J is the solution's: no second evaluation
                    break
                dq = J.T @ np.linalg.solve(J @ J.T + lam2, e)
                n = float(np.abs(dq).max())
                q = q + (dq if n <= max_step else dq * (max_step / n))
            else:                     # out of iterations: J at the last step's q
                q9 = list(q) + fingers
                twin.reset_joints(body, self.joints, q9)
                J = twin.jacobian(body, self.HAND_LINK, self._tip_local, q9)[:, :7]
            Q[k], res[k], sigma[k] = q, err, np.linalg.svd(J, compute_uv=False)[-1]
            q = Q[k]
        return Q, res, sigma

    def close(self) -> None:
        """Close the kinematic twin (the main world is owned by the caller)."""
        if self._twin is not None:
            self._twin.close()
            self._twin = None
