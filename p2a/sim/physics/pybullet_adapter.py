"""The one place that talks to PyBullet.

Every ``pybullet`` call of the project lives in :class:`PyBullet` (in the manner of
panda-gym's thin adapter): robot, task and scenarios only see NumPy arrays.
"""

from __future__ import annotations

import contextlib
import operator
import os
import sys

import numpy as np

__all__ = ["PyBullet"]


@contextlib.contextmanager
def _silenced():
    """Point the process's stdout / stderr (file descriptors 1, 2) at /dev/null for a while:
    PyBullet's C code prints its build time on import and ``argv[0]=`` on every connect."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:          # no such descriptors: nothing to silence
        yield
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


with _silenced():
    import pybullet as pb
    import pybullet_data
    from pybullet_utils.bullet_client import BulletClient


class PyBullet:
    """A PyBullet physics client with the handful of calls p2a needs.

    Args:
        gui: open the PyBullet window (``pybullet.GUI``) instead of ``DIRECT``.
        dt: fixed physics time step in seconds (1 kHz by default).
        gravity: world gravity vector (3,), m/s².

    Bodies are referred to by the integer ids the loaders return; joint and link
    indices are PyBullet's. Arrays come back as float64 NumPy arrays.

    Example:
        >>> sim = PyBullet()                       # DIRECT, 1 kHz, gravity on
        >>> robot = sim.load_urdf("franka_panda/panda.urdf")
        >>> q, dq = sim.joint_states(robot, [0, 1, 2])
        >>> q.shape
        (3,)
        >>> sim.close()
    """

    def __init__(self, gui: bool = False, dt: float = 1e-3,
                 gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)) -> None:
        self.gui = bool(gui)
        self.dt = float(dt)
        mode = pb.GUI if self.gui else pb.DIRECT
        with _silenced():
            self._c = BulletClient(connection_mode=mode)
        self._id = self._c._client  # hot-path calls go to pybullet directly with this id
        self._c.setAdditionalSearchPath(pybullet_data.getDataPath())
        self._c.setTimeStep(self.dt)
        self._c.setGravity(*gravity)
        if self.gui:
            self._c.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0)
        self._lines: list[int] = []

    # ------------------------------------------------------------------ lifecycle
    def close(self) -> None:
        """Disconnect (idempotent)."""
        if getattr(self, "_c", None) is not None:
            try:
                self._c.disconnect()
            except pb.error:
                pass
            self._c = None

    def __enter__(self) -> PyBullet:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    def step(self) -> None:
        """Advance the world by one time step ``dt``."""
        pb.stepSimulation(physicsClientId=self._id)

    # ------------------------------------------------------------------ bodies
    def load_urdf(self, file: str, base_position=(0.0, 0.0, 0.0),
                  base_orientation=(0.0, 0.0, 0.0, 1.0), fixed_base: bool = True,
                  self_collision: bool = False) -> int:
        """Load a URDF (path relative to ``pybullet_data`` or absolute); returns the body id."""
        flags = pb.URDF_USE_INERTIA_FROM_FILE
        if self_collision:
            flags |= pb.URDF_USE_SELF_COLLISION
        return self._c.loadURDF(file, basePosition=list(base_position),
                                baseOrientation=list(base_orientation),
                                useFixedBase=fixed_base, flags=flags)

    def create_box(self, half_extents, position, rgba=(1, 1, 1, 1), collision: bool = False) -> int:
        """A static box (visual only unless ``collision``); returns the body id."""
        vis = self._c.createVisualShape(pb.GEOM_BOX, halfExtents=list(half_extents),
                                        rgbaColor=list(rgba))
        col = (self._c.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half_extents))
               if collision else -1)
        return self._c.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col,
                                       baseVisualShapeIndex=vis, basePosition=list(position))

    def create_cylinder(self, radius: float, length: float, position=(0, 0, 0),
                        rgba=(0.1, 0.1, 0.1, 1)) -> int:
        """A visual-only, massless cylinder (no collision); move it with :meth:`set_base_pose`."""
        vis = self._c.createVisualShape(pb.GEOM_CYLINDER, radius=radius, length=length,
                                        rgbaColor=list(rgba))
        return self._c.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1,
                                       baseVisualShapeIndex=vis, basePosition=list(position))

    def set_base_pose(self, body: int, position, R: np.ndarray) -> None:
        """Teleport a body's base to ``position`` (3,) with rotation matrix ``R`` (3, 3)."""
        self._c.resetBasePositionAndOrientation(body, list(position), _quat_from_matrix(R))

    def disable_collisions(self, body: int) -> None:
        """Let ``body`` pass through everything (geometric contact is used instead)."""
        for link in range(-1, self._c.getNumJoints(body)):
            self._c.setCollisionFilterGroupMask(body, link, 0, 0)

    def set_link_damping(self, body: int, linear: float = 0.0, angular: float = 0.0) -> None:
        """Set PyBullet's per-link velocity damping (it defaults to 0.04, not in the model)."""
        for link in range(-1, self._c.getNumJoints(body)):
            self._c.changeDynamics(body, link, linearDamping=linear, angularDamping=angular)

    # ------------------------------------------------------------------ joints
    def joint_info(self, body: int) -> list[dict]:
        """Per joint: index, name, type ('revolute'|'prismatic'|'fixed'|...), limits, link name."""
        names = {pb.JOINT_REVOLUTE: "revolute", pb.JOINT_PRISMATIC: "prismatic",
                 pb.JOINT_FIXED: "fixed"}
        out = []
        for j in range(self._c.getNumJoints(body)):
            i = self._c.getJointInfo(body, j)
            out.append(dict(index=j, name=i[1].decode(), type=names.get(i[2], "other"),
                            lower=i[8], upper=i[9], effort=i[10], velocity=i[11],
                            link=i[12].decode()))
        return out

    def disable_motors(self, body: int, joints) -> None:
        """Switch off PyBullet's default velocity motors so that torque control acts alone."""
        joints = list(joints)
        self._c.setJointMotorControlArray(body, joints, pb.VELOCITY_CONTROL,
                                          forces=[0.0] * len(joints))

    def reset_joints(self, body: int, joints, q, dq=None) -> None:
        """Teleport joint positions (and velocities, default zero)."""
        dq = np.zeros(len(q)) if dq is None else dq
        pb.resetJointStatesMultiDof(body, list(joints), [[float(x)] for x in q],
                                    targetVelocities=[[float(x)] for x in dq],
                                    physicsClientId=self._id)

    def joint_states(self, body: int, joints) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities, each (n,)."""
        st = pb.getJointStates(body, joints, physicsClientId=self._id)
        return (np.fromiter((s[0] for s in st), float, len(st)),
                np.fromiter((s[1] for s in st), float, len(st)))

    def joint_states_lists(self, body: int, joints) -> tuple[list, list]:
        """Positions and velocities as Python lists (the form PyBullet's model calls take)."""
        st = pb.getJointStates(body, joints, physicsClientId=self._id)
        return list(map(_FIRST, st)), list(map(_SECOND, st))

    def set_torques(self, body: int, joints, tau) -> None:
        """Apply joint torques (N·m / N) for the next step."""
        pb.setJointMotorControlArray(body, joints, pb.TORQUE_CONTROL, forces=list(tau),
                                     physicsClientId=self._id)

    # ------------------------------------------------------------------ dynamics
    def mass_matrix(self, body: int, q) -> np.ndarray:
        """Joint-space inertia M(q), (n, n) over all movable joints."""
        return np.asarray(pb.calculateMassMatrix(body, list(q), physicsClientId=self._id))

    def jacobian(self, body: int, link: int, local_position, q, dq=None) -> np.ndarray:
        """Geometric Jacobian (6, n) = [linear; angular] of a point on ``link``.

        ``local_position``: offset from the link's URDF origin, in the axes of its inertial
        frame (what PyBullet 3.2 actually does; its docs say "around its centre of mass").
        """
        z = [0.0] * len(q)
        lin, ang = pb.calculateJacobian(body, link, list(local_position), list(q),
                                        z if dq is None else list(dq), z,
                                        physicsClientId=self._id)
        return np.array((lin, ang)).reshape(6, len(q))

    def inverse_dynamics(self, body: int, q, dq, ddq) -> tuple:
        """Recursive Newton–Euler τ = M q̈ + C q̇ + g, n floats (a tuple, as PyBullet gives
        it: the 1 kHz loop takes it apart without NumPy calls)."""
        return pb.calculateInverseDynamics(body, list(q), list(dq), list(ddq),
                                           physicsClientId=self._id)

    def inverse_kinematics(self, body: int, link: int, position, R, rest=None,
                           iterations: int = 200) -> np.ndarray:
        """Joint positions (all movable joints) placing ``link``'s frame at a pose."""
        kw = {}
        if rest is not None:
            n = len(rest)
            kw = dict(lowerLimits=[-7.0] * n, upperLimits=[7.0] * n, jointRanges=[14.0] * n,
                      restPoses=list(rest))
        q = self._c.calculateInverseKinematics(body, link, list(position), _quat_from_matrix(R),
                                               maxNumIterations=iterations,
                                               residualThreshold=1e-10, **kw)
        return np.asarray(q)

    # ------------------------------------------------------------------ kinematics
    def link_frame(self, body: int, link: int, point=None) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation R (3, 3) of a link's URDF frame; with ``point``
        (3,) in the link frame, the position is that point's, origin + R · point."""
        s = pb.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=self._id)
        R = _rows_from_quat(s[5])   # no second call into PyBullet
        x, y, z = s[4]
        if point is not None:   # three dot products of three floats: plain Python is fastest
            a, b, c = point
            x += R[0][0] * a + R[0][1] * b + R[0][2] * c
            y += R[1][0] * a + R[1][1] * b + R[1][2] * c
            z += R[2][0] * a + R[2][1] * b + R[2][2] * c
        return np.array((x, y, z)), np.array(R)

    def link_inertial_offset(self, body: int, link: int) -> tuple[np.ndarray, np.ndarray]:
        """Centre-of-mass frame relative to the URDF link frame: position (3,), rotation (3, 3)."""
        s = self._c.getLinkState(body, link)
        return np.asarray(s[2]), _matrix_from_quat(s[3])

    def apply_external_force(self, body: int, link: int, force, position) -> None:
        """Push ``link`` with a world-frame force (3,) N at a world point (3,), for one step."""
        self._c.applyExternalForce(body, link, list(force), list(position), pb.WORLD_FRAME)

    # ------------------------------------------------------------------ drawing
    def draw_line(self, a, b, rgb=(0.0, 0.0, 1.0), width: float = 3.0) -> None:
        """A permanent debug line (shown in GUI mode only; a no-op in DIRECT)."""
        if self.gui:
            self._lines.append(self._c.addUserDebugLine(list(a), list(b), list(rgb), width, 0))

    def camera_image(self, target, distance: float = 1.2, yaw: float = 50.0, pitch: float = -35.0,
                     width: int = 320, height: int = 240, fov: float = 50.0):
        """RGB image (H, W, 3) uint8 from the TinyRenderer, plus the 4x4 view and projection
        matrices (row-major, column-vector convention) for projecting world points."""
        view = self._c.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0, 2)
        proj = self._c.computeProjectionMatrixFOV(fov, width / height, 0.05, 5.0)
        img = self._c.getCameraImage(width, height, view, proj, renderer=pb.ER_TINY_RENDERER)
        rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))[..., :3]
        V = np.asarray(view).reshape(4, 4).T
        P = np.asarray(proj).reshape(4, 4).T
        return rgb.copy(), V, P


_FIRST, _SECOND = operator.itemgetter(0), operator.itemgetter(1)


def _matrix_from_quat(q) -> np.ndarray:
    """Rotation matrix (3, 3) from a PyBullet quaternion (x, y, z, w), normalised as Bullet's
    own ``getMatrixFromQuaternion`` does (s = 2 / |q|²)."""
    return np.array(_rows_from_quat(q))


def _rows_from_quat(q) -> list:
    """:func:`_matrix_from_quat` as three rows of Python floats."""
    x, y, z, w = q
    s = 2.0 / (x * x + y * y + z * z + w * w)
    return [
        [1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
        [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
        [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)],
    ]


def _quat_from_matrix(R) -> list[float]:
    """PyBullet quaternion (x, y, z, w) from a rotation matrix (3, 3)."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        w, x = 0.25 * s, (R[2, 1] - R[1, 2]) / s
        y, z = (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        w, x = (R[2, 1] - R[1, 2]) / s, 0.25 * s
        y, z = (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        w, x = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s
        y, z = 0.25 * s, (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        w, x = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s
        y, z = (R[1, 2] + R[2, 1]) / s, 0.25 * s
    return [float(x), float(y), float(z), float(w)]
