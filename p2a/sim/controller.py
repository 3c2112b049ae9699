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
        q0: null-space rest posture (7,).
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
        self._zero6 = np.zeros(6)
        self._buf = np.zeros(151)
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

    def _pack(self, m: RobotModel, p_d, R_d, v_d, a_d) -> torch.Tensor:
        """Everything one step needs in one float64 buffer (one NumPy → torch conversion).

        Layout: M (49) | J (42) | h (7) | q (7) | q̇ (7) | p − p_d (3) | ẍ_d − J̇q̇ (6) |
        ẋ_d (6) | R (9) | R_d (9)."""
        x = self._buf
        x[0:49] = m.M.reshape(49)
        x[49:91] = m.J.reshape(42)
        x[91:98] = m.h
        x[98:105] = m.q
        x[105:112] = m.dq
        x[112:115] = m.p - p_d
        x[115:121] = -m.Jdot_dq
        x[127:133] = 0.0
        if a_d is not None:
            x[115:118] += a_d
        if v_d is not None:
            x[121:124] = v_d
        else:
            x[121:124] = 0.0
        x[133:142] = m.R.reshape(9)
        x[142:151] = np.asarray(R_d, float).reshape(9)
        return torch.from_numpy(x)

    def _pack_np(self, m, p_d, R_d, v_d, a_d) -> np.ndarray:
        self._pack(m, p_d, R_d, v_d, a_d)
        if self._np is None:
            self._np = (-self.K_null.numpy(), self.D_null.numpy(), self.q0.numpy(),
                        self.K.numpy(), self.D.numpy(), _W.numpy())
        return self._buf

    def _inputs(self, m: RobotModel, p_d, R_d, v_d, a_d):
        x = self._pack(m, p_d, R_d, v_d, a_d).clone()
        return (x[0:49].view(7, 7), x[49:91].view(6, 7), x[91:98], x[98:105], x[105:112],
                x[112:115], x[115:121], x[121:127], x[133:142].view(3, 3),
                x[142:151].view(3, 3))

    def terms(self, m: RobotModel, p_d, R_d, v_d=None, a_d=None) -> ControlTerms:
        """All named terms of the law, computed literally (slower; for tests and plots).

        ``p_d, v_d, a_d``: desired pen-tip position, velocity, acceleration (3,); the desired
        angular velocity and acceleration are zero (the pen's orientation is held).
        """
        M, J, h, q, dq, pe, _, xd_dot, R, R_d = self._inputs(m, p_d, R_d, v_d, a_d)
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
        if self.backend == "numpy":
            tau = _law_numpy(self._pack_np(m, p_d, R_d, v_d, a_d), self._np)
        else:
            with torch.inference_mode():   # no autograd bookkeeping: ~30% less overhead
                tau = self._law(self._pack(m, p_d, R_d, v_d, a_d), self._mK_null, self.D_null,
                                self.q0, self.K, self.D, _W).numpy()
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


def _law(x, mK_null, D_null, q0, K, D, W):
    """τ = Jᵀ[Λ(ẍ_d − J̇q̇ + Xᵀ(h − τ0)) − K x̃ − D x̃̇] + τ0 with X = M⁻¹Jᵀ.

    Equal to τ = JᵀF + Nτ0 because J#ᵀ = ΛXᵀ and Nτ0 = τ0 − JᵀJ#ᵀτ0; and
    R_d φ̃ = vee(½(R R_dᵀ − R_d Rᵀ)) = W·vec(R R_dᵀ). ``x``: the buffer of
    :meth:`TaskSpaceImpedance._pack` (``acc`` = ẍ_d − J̇q̇, ``pe`` = p − p_d).
    """
    parts = x.split([49, 42, 7, 7, 7, 3, 6, 6, 6, 9, 9])   # one op, views into x
    M, J = parts[0].view(7, 7), parts[1].view(6, 7)
    h, q, dq, pe, acc, xd_dot = parts[2], parts[3], parts[4], parts[5], parts[6], parts[7]
    R, R_dT = parts[9].view(3, 3), parts[10].view(3, 3).mT
    Jt = J.mT
    tau0 = torch.addcmul(mK_null * (q - q0), D_null, dq, value=-1.0)
    # one solve gives M⁻¹Jᵀ and M⁻¹(h − τ0); J·[M⁻¹Jᵀ | M⁻¹(h − τ0)] = [Λ⁻¹ | Xᵀ(h − τ0)]
    B = torch.cat((Jt, (h - tau0).unsqueeze(1)), 1)
    JX = J @ torch.cholesky_solve(B, torch.linalg.cholesky_ex(M)[0])
    b = (acc + JX[:, 6]).unsqueeze(1)
    Lam_b = torch.cholesky_solve(b, torch.linalg.cholesky_ex(JX[:, :6])[0]).squeeze(1)
    phi = W @ (R @ R_dT).reshape(9)
    x_err = torch.cat((pe, phi))
    xdot_err = torch.addmv(xd_dot, J, dq, beta=-1.0)
    G = torch.addcmul(K * x_err, D, xdot_err)
    return torch.addmv(tau0, Jt, Lam_b - G)


def _law_numpy(x, params):
    """:func:`_law` in float64 NumPy (same buffer layout, same regrouping)."""
    mK_null, D_null, q0, K, D, W = params
    M = x[0:49].reshape(7, 7)
    J = x[49:91].reshape(6, 7)
    h, q, dq, pe = x[91:98], x[98:105], x[105:112], x[112:115]
    acc, xd_dot = x[115:121], x[121:127]
    R, R_d = x[133:142].reshape(3, 3), x[142:151].reshape(3, 3)
    tau0 = mK_null * (q - q0) - D_null * dq
    B = np.empty((7, 7))
    B[:, :6] = J.T
    B[:, 6] = h - tau0
    JX = J @ np.linalg.solve(M, B)
    Lam_b = np.linalg.solve(JX[:, :6], acc + JX[:, 6])
    x_err = np.concatenate((pe, W @ (R @ R_d.T).reshape(9)))
    G = K * x_err + D * (J @ dq - xd_dot)
    return tau0 + J.T @ (Lam_b - G)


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

