"""Can the arm execute a board path? The board's drawable area, inverse-kinematics residuals
along the path and the joint limits, checked before the arm draws the path (p2a.sim.takeover.continuation)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Reach", "check_path"]


@dataclass
class Reach:
    """Which prefix of a path (K knots) the arm can execute.

    Attributes:
        feasible: how many leading knots can be executed (``total`` when all can).
        total: K.
        kind: ``"ok"``, ``"off_board"``, ``"unreachable"``, ``"singular"`` or
            ``"joint_limit"``.
        reason: a verb phrase naming the first bad knot, e.g. "leaves the board at knot 7
            of 40 ((u, v) = (0.290, 0.010) m)" ("" when all are fine).
        max_residual_mm: largest IK residual among the knots checked before the first bad one.
        checked: how many knots went through inverse kinematics.

    Example:
        >>> Reach(5, 5, "ok", "", 0.0, 3).ok
        True
    """

    feasible: int
    total: int
    kind: str
    reason: str
    max_residual_mm: float
    checked: int

    @property
    def ok(self) -> bool:
        return self.kind == "ok"


def _checked_indices(uv: np.ndarray, spacing: float) -> list[int]:
    """Knots at least ``spacing`` of path apart, the first and the last included."""
    idx, run = [0], 0.0
    steps = np.linalg.norm(np.diff(uv, axis=0), axis=1)
    for i, d in enumerate(steps, start=1):
        run += d
        if run >= spacing:
            idx.append(i)
            run = 0.0
    if idx[-1] != len(uv) - 1:
        idx.append(len(uv) - 1)
    return idx


def check_path(world, knots, tolerance: float | None = None, joint_margin: float | None = None,
               spacing: float | None = None, min_singular: float | None = None) -> Reach:
    """Check board knots (K, 2) or (K, 3) (u, v[, h]) from the arm's current posture.

    A knot is bad when it leaves the board's drawable area, when inverse kinematics (seeded
    along the path, so one continuous joint branch) leaves a residual above ``tolerance``
    (m), when the arm gets near a singularity there (smallest singular value of the pen-tip
    Jacobian below ``min_singular``: the arm is stretched out and the torques for the
    impedance law blow up), or when its joints come within ``joint_margin`` (rad) of a
    limit. Knots between two checked ones (``spacing`` m of path apart) count as feasible
    only up to the last good checked knot. Defaults come from ``world.cfg.reach``.

    Example:
        >>> from p2a.sim import World
        >>> with World() as w:
        ...     w.place([0.0, 0.0])
        ...     r = check_path(w, [[0.0, 0.0], [0.01, 0.0], [0.5, 0.0]])
        >>> r.feasible, r.kind
        (2, 'off_board')
    """
    cfg = world.cfg.reach
    tol = float(cfg["tolerance"] if tolerance is None else tolerance)
    margin = float(cfg["joint_margin"] if joint_margin is None else joint_margin)
    spacing = float(cfg["spacing"] if spacing is None else spacing)
    min_sv = float(cfg["min_singular"] if min_singular is None else min_singular)
    K = np.atleast_2d(np.asarray(knots, float))
    if K.shape[1] == 2:
        K = np.column_stack([K, np.zeros(len(K))])
    total = len(K)
    inside = world.board.in_workspace(K[:, :2])
    off = int(np.argmin(inside)) if not np.all(inside) else total
    idx = _checked_indices(K[:off, :2], spacing) if off else []
    robot = world.robot
    Q, res, sigma = robot.ik_path(world.board.to_world(K[idx]), world.R_d)
    lo, hi = robot.joint_limits[:, 0] + margin, robot.joint_limits[:, 1] - margin
    good_until, worst = 0, 0.0
    for n, (i, q, r, sv) in enumerate(zip(idx, Q, res, sigma)):
        where = f"at knot {i} of {total} ((u, v) = ({K[i, 0]:.3f}, {K[i, 1]:.3f}) m"
        if r > tol:
            return Reach(good_until, total, "unreachable",
                         f"is unreachable {where}, IK residual {r * 1e3:.1f} mm)", worst, n + 1)
        if sv < min_sv:
            return Reach(good_until, total, "singular",
                         f"stretches the arm to a singularity {where}, smallest singular value "
                         f"of J {sv:.3f} < {min_sv:g})", worst, n + 1)
        bad = np.nonzero((q < lo) | (q > hi))[0]
        if len(bad):
            j = int(bad[0])
            return Reach(good_until, total, "joint_limit",
                         f"takes joint {j + 1} to its limit {where}, {q[j]:.2f} rad, limits "
                         f"[{robot.joint_limits[j, 0]:.2f}, {robot.joint_limits[j, 1]:.2f}])",
                         worst, n + 1)
        worst = max(worst, float(r) * 1e3)
        good_until = i + 1     # the last checked knot is the prefix's last: then = off
    if off < total:
        return Reach(off, total, "off_board",
                     f"leaves the board at knot {off} of {total} ((u, v) = ({K[off, 0]:.3f}, "
                     f"{K[off, 1]:.3f}) m)", worst, len(idx))
    return Reach(total, total, "ok", "", worst, len(idx))
