"""The paper's task-space impedance controller (§II-B), in torch float64.

    Λ  = (J M⁻¹ Jᵀ)⁻¹                        task-space inertia
    J# = M⁻¹ Jᵀ Λ                            dynamically consistent inverse
    N  = I − Jᵀ J#ᵀ                          null-space projector
    F  = Λ ẍ_d + Γ ẋ_d − K_d x̃ − D_d x̃̇ + F_g
    τ  = Jᵀ F + N τ0,   τ0 = −K_N (q − q0) − D_N q̇
    φ̃  = ½ (R_dᵀ R − Rᵀ R_d)^∨               orientation error

Reading of the two model terms (the paper prints Γ as a vector that already contains q̇):
``Γẋ_d`` is taken as the paper's own expression ``J#ᵀ C q̇ − Λ J̇ q̇`` evaluated at the measured
velocity, and ``F_g = J#ᵀ g``; together ``J#ᵀ (C q̇ + g) − Λ J̇ q̇ = J#ᵀ h − Λ J̇ q̇`` with
``h`` from inverse dynamics at zero acceleration. The closed loop is then
``Λ x̃̈ + D_d x̃̇ + K_d x̃ = external`` in the task space. The orientation error is in the
desired frame; it is rotated by R_d into the world frame in which PyBullet's angular Jacobian
rows live. Only the null-space part N g of gravity is left to τ0 (it moves no task coordinate).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import torch

from .panda import PANDA_TORQUE_LIMITS, RobotModel

__all__ = ["TaskSpaceImpedance", "orientation_error", "ControlTerms"]

_F64 = torch.float64

# vee(½(A − Aᵀ)) = W · vec(A) for any 3x3 A (row-major vec): one matrix-vector product.
_W = torch.zeros(3, 9, dtype=_F64)
for _i, (_a, _b) in enumerate(((2, 1), (0, 2), (1, 0))):
    _W[_i, 3 * _a + _b] += 0.5
    _W[_i, 3 * _b + _a] -= 0.5


def orientation_error(R: torch.Tensor, R_d: torch.Tensor) -> torch.Tensor:
    """½ (R_dᵀR − RᵀR_d)^∨ in the desired frame, (3,); equals sin(θ)·u for R_dᵀR = Rot(u, θ).

    Example:
        >>> import torch
        >>> orientation_error(torch.eye(3, dtype=torch.float64), torch.eye(3, dtype=torch.float64))
        tensor([0., 0., 0.], dtype=torch.float64)
    """
    R = torch.as_tensor(R, dtype=_F64)
    R_d = torch.as_tensor(R_d, dtype=_F64)
    return _W @ (R_d.mT @ R).reshape(9)


@dataclass
class ControlTerms:
    """The named quantities of one control step (torch float64), for tests and plots."""

    Lambda: torch.Tensor   # (6, 6)
    J_sharp: torch.Tensor  # (7, 6)
    N: torch.Tensor        # (7, 7)
    F: torch.Tensor        # (6,)
    tau0: torch.Tensor     # (7,)
    tau: torch.Tensor      # (7,) before saturation
    x_err: torch.Tensor    # (6,) [p − p_d, R_d φ̃]
    xdot_err: torch.Tensor  # (6,)


class TaskSpaceImpedance:
    """Task-space impedance control of the pen tip (position + orientation, m = 6, n = 7).

    Args:
        K: task stiffness diagonal (6,) [N/m ×3, N·m/rad ×3].
        D: task damping diagonal (6,) [N·s/m ×3, N·m·s/rad ×3]. Rotational damping much above
            ~2 is numerically unstable at 1 kHz on this Panda (wrist inertia ≈ 0.01 kg·m²).
        K_null, D_null: null-space posture stiffness / damping (scalars or (7,)).
        q0: null-space rest posture (7,). These three are fixed at construction (the law
            holds them as one matrix); :meth:`set_gains` changes K and D.
        torque_limits: |τ_i| bounds (7,); commands are saturated and the event counted.
        script: run the per-step law through TorchScript (same numbers, less overhead).
        backend: ``"torch"`` (default) or ``"numpy"`` — the identical regrouped law in float64
            NumPy, for speed comparisons (tests check both agree with :meth:`terms`).

    Example:
        >>> from p2a.sim import PyBullet, Panda, TaskSpaceImpedance
        >>> sim = PyBullet(); robot = Panda(sim)
        >>> ctrl = TaskSpaceImpedance(q0=robot.q_home)
        >>> m = robot.model()
        >>> tau = ctrl.torque(m, p_d=m.p, R_d=m.R)     # hold the current pose
        >>> tau.shape
        (7,)
        >>> sim.close()
    """

    def __init__(self, K=(1500.0, 1500.0, 1500.0, 40.0, 40.0, 40.0),
                 D=(80.0, 80.0, 80.0, 2.0, 2.0, 2.0), K_null=10.0, D_null=1.0, q0=None,
                 torque_limits=PANDA_TORQUE_LIMITS, script: bool = True,
                 backend: str = "torch") -> None:
        if backend not in ("torch", "numpy"):
            raise ValueError(f"controller backend must be 'torch' or 'numpy', got {backend!r}")
        self.backend = backend
        self.set_gains(K, D)
        self._law = _get_law(script)
        self.K_null = torch.as_tensor(np.broadcast_to(np.asarray(K_null, float), (7,)).copy())
        self.D_null = torch.as_tensor(np.broadcast_to(np.asarray(D_null, float), (7,)).copy())
        self._mK_null = -self.K_null
        self.q0 = torch.as_tensor(np.zeros(7) if q0 is None else np.asarray(q0, float).copy())
        self.torque_limits = np.asarray(torque_limits, float)
        self._I7 = torch.eye(7, dtype=_F64)
        # τ0 = A0 · [q; q̇; 1] (the null-space posture law as one matrix-vector product)
        self._A0 = torch.cat((torch.diag(self._mK_null), torch.diag(-self.D_null),
                              (self.K_null * self.q0).unsqueeze(1)), 1)
        self._io = _StepBuffers()
        self._np = None
        self.max_ratio = 0.0       # max |τ_i| / τ_max,i seen (before saturation)
        self.saturated_steps = 0   # control steps in which at least one joint was clipped
        self.last_ratio = 0.0      # the last step's max |τ_i| / τ_max,i, its joint (0-based)
        self.last_joint = 0
        self.last_saturated = False

    def set_gains(self, K, D) -> None:
        """Replace the task stiffness / damping diagonals (6,), e.g. for a compliant mode."""
        K = np.broadcast_to(np.asarray(K, float), (6,)).copy()
        D = np.broadcast_to(np.asarray(D, float), (6,)).copy()
        if np.any(K < 0) or np.any(D < 0):
            raise ValueError("stiffness and damping must be non-negative")
        self.K = torch.as_tensor(K)
        self.D = torch.as_tensor(D)
        self._np = None   # NumPy copies of the parameters, rebuilt on next use

    def reset_stats(self) -> None:
        self.max_ratio, self.saturated_steps = 0.0, 0

    def _params_np(self) -> tuple:
        if self._np is None:
            self._np = (self._A0.numpy(), self.K.numpy(), self.D.numpy(), _W.numpy())
        return self._np

    def terms(self, m: RobotModel, p_d, R_d, v_d=None, a_d=None) -> ControlTerms:
        """All named terms of the law, computed literally (slower; for tests and plots).

        ``p_d, v_d, a_d``: desired pen-tip position, velocity, acceleration (3,); the desired
        angular velocity and acceleration are zero (the pen's orientation is held).
        """
        M, J, h, q, dq = (torch.as_tensor(np.asarray(a, float)) for a in (m.M, m.J, m.h, m.q, m.dq))
        pe = torch.as_tensor(m.p - np.asarray(p_d, float))
        R, R_d = torch.as_tensor(m.R), torch.as_tensor(np.asarray(R_d, float))
        xd_dot = torch.zeros(6, dtype=_F64)
        if v_d is not None:
            xd_dot[:3] = torch.as_tensor(np.asarray(v_d, float))
        xd_ddot = torch.zeros(6, dtype=_F64)
        if a_d is not None:
            xd_ddot[:3] = torch.as_tensor(np.asarray(a_d, float))
        Jt = J.mT
        Minv = torch.linalg.inv(M)
        Lam = torch.linalg.inv(J @ Minv @ Jt)                      # Λ = (J M⁻¹ Jᵀ)⁻¹
        Js = Minv @ Jt @ Lam                                       # J# = M⁻¹ Jᵀ Λ
        N = self._I7 - Jt @ Js.mT                                  # N = I − Jᵀ J#ᵀ
        phi = R_d @ orientation_error(R, R_d)                      # φ̃, rotated to the world
        x_err = torch.cat((pe, phi))
        xdot_err = J @ dq - xd_dot
        gamma_plus_Fg = Js.mT @ h - Lam @ torch.from_numpy(m.Jdot_dq)   # Γẋ_d + F_g
        F = Lam @ xd_ddot + gamma_plus_Fg - self.K * x_err - self.D * xdot_err
        tau0 = -self.K_null * (q - self.q0) - self.D_null * dq
        tau = Jt @ F + N @ tau0
        return ControlTerms(Lam, Js, N, F, tau0, tau, x_err, xdot_err)

    def torque(self, m: RobotModel, p_d, R_d, v_d=None, a_d=None) -> np.ndarray:
        """Joint torques (7,) for the desired pen pose, saturated to the torque limits.

        The same law as :meth:`terms`, regrouped into few tensor ops (see :func:`_law`).
        """
        # the step's inputs into the shared buffers (NumPy views of torch tensors: no
        # conversion, no per-step tensor)
        self._io.fill(m, p_d, R_d, v_d, a_d)
        if self.backend == "numpy":
            tau = _law_numpy(self._io, self._params_np())
        else:
            with torch.inference_mode():   # no autograd bookkeeping: ~30% less overhead
                tau = self._law(*self._io.args, self._A0, self.K, self.D, _W).numpy()
        ratio = np.abs(tau) / self.torque_limits
        j = int(ratio.argmax())
        r = float(ratio[j])
        self.last_ratio, self.last_joint, self.last_saturated = r, j, r > 1.0
        if r > self.max_ratio:
            self.max_ratio = r
        if r > 1.0:
            self.saturated_steps += 1
            tau = np.clip(tau, -self.torque_limits, self.torque_limits)
        return tau


class _StepBuffers:
    """One control step's inputs, preallocated once: torch tensors with NumPy views, filled
    by :meth:`fill` in place, and the views of them the law reads (made once, not per step).

    ``kkt`` (13, 13) = [[M, Jᵀ], [J, 0]] and ``rhs`` (13,) = [h − τ0 (the law writes it);
    J̇q̇ − ẍ_d]; ``J`` (6, 7); ``qdq1`` (15,) = [q; q̇; 1]; ``x_err`` (6,) = [p − p_d; R_d φ̃
    (the law writes it)]; ``xd_dot`` (6,); ``R``, ``R_dT`` (3, 3); ``RR`` (3, 3) scratch."""

    def __init__(self):
        def zeros(*shape):
            return torch.zeros(shape, dtype=_F64)

        self.kkt, self.rhs, self.h, self.J = zeros(13, 13), zeros(13), zeros(7), zeros(6, 7)
        self.qdq1, self.x_err, self.xd_dot = zeros(15), zeros(6), zeros(6)
        self.R, self.R_dT, self.RR = zeros(3, 3), zeros(3, 3), zeros(3, 3)
        self.qdq1[14] = 1.0
        self.n = {k: getattr(self, k).numpy() for k in
                  ("kkt", "rhs", "h", "J", "qdq1", "x_err", "xd_dot", "R", "R_dT")}
        self.args = (self.kkt, self.rhs, self.rhs[:7], self.h, self.J, self.J.mT,
                     self.qdq1[7:14], self.qdq1, self.x_err, self.x_err[3:], self.R, self.R_dT,
                     self.RR, self.RR.view(9), self.xd_dot)

    def fill(self, m: RobotModel, p_d, R_d, v_d, a_d) -> None:
        n = self.n
        kkt = n["kkt"]
        kkt[:7, :7] = m.M
        kkt[7:, :7] = m.J
        kkt[:7, 7:] = m.J.T
        n["J"][:] = m.J
        n["h"][:] = m.h
        n["qdq1"][:7] = m.q
        n["qdq1"][7:14] = m.dq
        rhs = n["rhs"]
        rhs[7:] = m.Jdot_dq
        if a_d is not None:
            rhs[7:10] -= a_d
        n["x_err"][:3] = m.p - p_d
        n["xd_dot"][:3] = 0.0 if v_d is None else v_d
        n["R"][:] = m.R
        n["R_dT"][:] = np.asarray(R_d, float).T


def _law(kkt, rhs, rhs_top, h, J, Jt, dq, qdq1, x_err, phi, R, R_dT, RR, RR9, xd_dot,
         A0, K, D, W):
    """τ = τ0 + Jᵀ(μ − K x̃ − D x̃̇), with μ = Λ(ẍ_d − J̇q̇ + J M⁻¹(h − τ0)) from one solve of
    the KKT system [[M, Jᵀ], [J, 0]] [y; μ] = [h − τ0; J̇q̇ − ẍ_d].

    Eliminating y gives Λ⁻¹μ = ẍ_d − J̇q̇ + J M⁻¹(h − τ0), so τ equals τ = JᵀF + Nτ0
    (J#ᵀ = Λ J M⁻¹, Nτ0 = τ0 − JᵀJ#ᵀτ0), in eleven tensor ops instead of two Cholesky
    factorisations and solves; R_d φ̃ = vee(½(R R_dᵀ − R_d Rᵀ)) = W·vec(R R_dᵀ). The
    arguments are :class:`_StepBuffers`' ``args`` (``rhs_top`` = rhs[:7], ``phi`` =
    x_err[3:], ``RR9`` = RR viewed flat are written in place), then A0 (τ0 = A0 [q; q̇; 1]),
    K, D and W.
    """
    tau0 = torch.mv(A0, qdq1)
    torch.sub(h, tau0, out=rhs_top)
    mu = torch.linalg.solve_ex(kkt, rhs)[0][7:]
    torch.matmul(R, R_dT, out=RR)
    torch.mv(W, RR9, out=phi)
    G = torch.addcmul(K * x_err, D, torch.addmv(xd_dot, J, dq, beta=-1.0))
    return torch.addmv(tau0, Jt, mu - G)


def _law_numpy(io: _StepBuffers, params):
    """:func:`_law` in float64 NumPy (the same buffers, the same regrouping)."""
    A0, K, D, W = params
    n = io.n
    tau0 = A0 @ n["qdq1"]
    rhs = n["rhs"]
    rhs[:7] = n["h"] - tau0
    mu = np.linalg.solve(n["kkt"], rhs)[7:]
    x_err = n["x_err"]
    x_err[3:] = W @ (n["R"] @ n["R_dT"]).reshape(9)
    J = n["J"]
    G = K * x_err + D * (J @ n["qdq1"][7:14] - n["xd_dot"])
    return tau0 + J.T @ (mu - G)


def _scripted(fn):
    """TorchScript the law when possible (about 40% less per-step overhead), else eager."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return torch.jit.script(fn)
    except Exception:  # pragma: no cover - TorchScript unavailable
        return fn


_law_scripted = None


def _get_law(script: bool):
    global _law_scripted
    if not script:
        return _law
    if _law_scripted is None:
        _law_scripted = _scripted(_law)
    return _law_scripted

