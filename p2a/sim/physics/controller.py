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

from dataclasses import dataclass

import numpy as np
import torch

from p2a.sim.physics.panda import PANDA_TORQUE_LIMITS, RobotModel
from p2a.sim.physics.world_config import GAINS

__all__ = ["TaskSpaceImpedance", "orientation_error", "ControlTerms", "GainMatrix", "Z_LAYOUT"]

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

    def __init__(self, K=GAINS["K"], D=GAINS["D"], K_null=GAINS["K_null"], D_null=GAINS["D_null"],
                 q0=None, torque_limits=PANDA_TORQUE_LIMITS, backend: str = GAINS["backend"]) -> None:
        if backend not in ("torch", "numpy"):
            raise ValueError(f"controller backend must be 'torch' or 'numpy', got {backend!r}")
        self.backend = backend
        self.set_gains(K, D)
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
        self._B = torch.zeros(7, 46, dtype=_F64)   # the gain matrix (GainMatrix)
        self._B_from = (None, None)                 # the (M, J) arrays B was built from
        self.rebuilds = 0                           # how many times B was built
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
        self._B_from = (None, None)   # B depends on the gains: rebuilt at the next step
        self._gains = None            # the GainMatrix of these gains, made at first use

    def reset_stats(self) -> None:
        self.max_ratio, self.saturated_steps = 0.0, 0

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

        The same law as :meth:`terms`, regrouped as τ = B z (:class:`GainMatrix`): the gain
        matrix B (7, 46) is a function of M and J and is rebuilt only when the snapshot
        carries other M or J arrays than the last one did (:class:`~p2a.sim.physics.panda.Panda`
        hands out the same arrays until it evaluates them again, and never changes them in
        place); z holds the step's measurements. The step's work is then one
        matrix-vector product.
        """
        if m.M is not self._B_from[0] or m.J is not self._B_from[1]:
            self._rebuild(m)
        io = self._io
        io.fill(m, p_d, R_d, v_d, a_d)   # into NumPy views of the torch buffer z
        if self.backend == "numpy":
            tau = self._B.numpy() @ io.zn
        else:   # into a preallocated tensor, returned as a NumPy copy (callers may keep it)
            torch.mv(self._B, io.z, out=io.tau)
            tau = io.tau_n.copy()
        ratios = [abs(t) / lim for t, lim in zip(tau.tolist(), self.torque_limits.tolist())]
        r = max(ratios)
        j = ratios.index(r)
        self.last_ratio, self.last_joint, self.last_saturated = r, j, r > 1.0
        if r > self.max_ratio:
            self.max_ratio = r
        if r > 1.0:
            self.saturated_steps += 1
            tau = np.clip(tau, -self.torque_limits, self.torque_limits)
        return tau

    def _rebuild(self, m: RobotModel) -> None:
        if self._gains is None:
            self._gains = GainMatrix(self._A0, self.K, self.D)
        self._gains.build(m.M, m.J, self._B.numpy() if self.backend == "numpy" else self._B)
        self._B_from = (m.M, m.J)
        self.rebuilds += 1


#: the layout of the measurement vector z of :class:`GainMatrix`: name → slice
Z_LAYOUT = dict(q=slice(0, 7), dq=slice(7, 14), one=slice(14, 15), h=slice(15, 22),
                rhs=slice(22, 28), pe=slice(28, 31), RR=slice(31, 40), xd_dot=slice(40, 46))


class GainMatrix:
    """The matrix B (7, 46) of the law τ = B z as a function of M and J, for

        z = [q; q̇; 1; h; J̇q̇ − ẍ_d; p − p_d; vec(R R_dᵀ); ẋ_d]   (46,)   (``Z_LAYOUT``).

    With S = J#ᵀ = Λ J M⁻¹, the law τ = JᵀF + Nτ0 of :meth:`TaskSpaceImpedance.terms` is

        τ = (I − JᵀS) τ0 + JᵀS h − JᵀΛ (J̇q̇ − ẍ_d) − JᵀK x̃ − JᵀD (J q̇ − ẋ_d),

    with τ0 = A0 [q; q̇; 1] and R_d φ̃ = W vec(R R_dᵀ): linear in z while M and J stay
    fixed. [S, −Λ] is the bottom block row of the inverse of the KKT matrix
    [[M, Jᵀ], [J, 0]], so B = C + Jᵀ (E + [S, −Λ] P) with constant C, P and E (E's q̇
    columns −D J aside). :meth:`build` takes one 13 × 13 factorisation, a solve and a
    product.

    Args:
        A0: the null-space posture law (7, 15); K, D: the gain diagonals (6,) (torch).

    Example:
        >>> import numpy as np, torch
        >>> one = torch.ones(6, dtype=torch.float64)
        >>> g = GainMatrix(torch.zeros(7, 15, dtype=torch.float64), one, one)
        >>> B = torch.empty(7, 46, dtype=torch.float64)
        >>> g.build(np.eye(7), np.eye(6, 7), B)
        >>> float(B[:, Z_LAYOUT["h"]].trace())   # JᵀS = JᵀJ here: h passes on its task rows
        6.0
    """

    def __init__(self, A0: torch.Tensor, K: torch.Tensor, D: torch.Tensor) -> None:
        L = Z_LAYOUT
        self.C = torch.zeros(7, 46, dtype=_F64)
        self.C[:, :15] = A0
        self.P = torch.zeros(13, 46, dtype=_F64)
        self.P[:7, :15] = -A0
        self.P[:7, L["h"]] = torch.eye(7, dtype=_F64)
        self.P[7:, L["rhs"]] = torch.eye(6, dtype=_F64)
        self.E = torch.zeros(6, 46, dtype=_F64)
        self.E[:3, L["pe"]] = -torch.diag(torch.as_tensor(K[:3], dtype=_F64))
        self.E[3:, L["RR"]] = -(torch.as_tensor(K[3:], dtype=_F64)[:, None] * _W)
        self.E[:, L["xd_dot"]] = torch.diag(torch.as_tensor(D, dtype=_F64))
        self.kkt, self.Y = torch.zeros(13, 13, dtype=_F64), torch.zeros(6, 46, dtype=_F64)
        # NumPy views of the buffers: small fills are cheaper through NumPy than torch indexing
        self._n = {k: getattr(self, k).numpy() for k in ("C", "P", "E", "kkt", "Y")}
        self._mD = -np.asarray(D, float)[:, None]

    def build(self, M, J, out) -> None:
        """Write B for M (7, 7) and J (6, 7) (NumPy) into ``out`` (7, 46): a torch tensor
        (built with torch), or a NumPy array (built with NumPy)."""
        n = self._n
        kkt, E = n["kkt"], n["E"]
        kkt[:7, :7] = M
        kkt[7:, :7] = J
        kkt[:7, 7:] = J.T
        E[:, Z_LAYOUT["dq"]] = self._mD * J
        if isinstance(out, np.ndarray):
            np.matmul(np.linalg.inv(kkt)[7:], n["P"], out=n["Y"])
            n["Y"] += E
            np.matmul(J.T, n["Y"], out=out)
            out += n["C"]
        else:   # an LU factorisation and solve: half the cost of torch's inverse here
            LU, pivots, _ = torch.linalg.lu_factor_ex(self.kkt)
            torch.add(self.E, torch.linalg.lu_solve(LU, pivots, self.P)[7:], out=self.Y)
            torch.addmm(self.C, torch.from_numpy(np.asarray(J, float)).mT, self.Y, out=out)


class _StepBuffers:
    """One control step's measurement vector z (46,) of :class:`GainMatrix` and the torques
    τ (7,): torch tensors preallocated once, z filled in place through its NumPy view by
    :meth:`fill`."""

    _ONE, _ZERO3, _ZERO6 = np.ones(1), np.zeros(3), np.zeros(6)

    def __init__(self):
        self.z = torch.zeros(46, dtype=_F64)
        self.zn = self.z.numpy()
        self.tau = torch.zeros(7, dtype=_F64)   # the torch law's output
        self.tau_n = self.tau.numpy()

    def fill(self, m: RobotModel, p_d, R_d, v_d, a_d) -> None:
        # one concatenation into z: fewer NumPy calls than a slice assignment per part
        rhs = m.Jdot_dq if a_d is None else m.Jdot_dq - np.concatenate((a_d, self._ZERO3))
        xd_dot = self._ZERO6 if v_d is None else np.concatenate((v_d, self._ZERO3))
        RR = (m.R @ np.asarray(R_d, float).T).reshape(9)
        np.concatenate((m.q, m.dq, self._ONE, m.h, rhs, m.p - p_d, RR, xd_dot), out=self.zn)
