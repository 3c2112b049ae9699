"""Desired pen paths: smooth time-parametrised curves through knots (NumPy)."""

from __future__ import annotations

import numpy as np

__all__ = ["PathReference"]


def _ramp(x):
    """Smooth rate profile 0 → 1 on [0, 1] (3x² − 2x³), its integral and derivative."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x), x ** 3 - 0.5 * x ** 4, 6 * x * (1 - x)


class PathReference:
    """Position, velocity, acceleration along knots sampled every ``dt`` seconds.

    A Catmull–Rom (C¹ cubic Hermite) curve through the knots, traversed at the knots'
    own rate after a smooth start from rest and before a smooth stop (each ``ramp`` s),
    then held at the last knot. Works in any dimension (board (u, v, h) here).

    Args:
        knots: (K, d) points, K ≥ 2.
        dt: knot period, s (20 Hz = 0.05).
        ramp: duration of the start / stop ramps, s (shortened for very short paths).
        t0: time of the first knot.

    Example:
        >>> ref = PathReference([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]], dt=0.05, ramp=0.05)
        >>> p, v, a = ref.sample([0.0, 10.0])
        >>> p.round(3).tolist()
        [[0.0, 0.0], [0.02, 0.0]]
    """

    def __init__(self, knots, dt: float = 0.05, ramp: float = 0.3, t0: float = 0.0) -> None:
        P = np.atleast_2d(np.asarray(knots, float))
        if len(P) < 2:
            P = np.vstack([P, P])
        self.P = P
        self.dt = float(dt)
        self.t0 = float(t0)
        U = len(P) - 1                               # knot-units to travel
        self.ramp = float(min(ramp, U * self.dt))    # ramps eat ramp/2 of progress each
        self.U = U
        self.duration = U * self.dt + self.ramp
        m = np.empty_like(P)
        m[1:-1] = 0.5 * (P[2:] - P[:-2])
        m[0], m[-1] = P[1] - P[0], P[-1] - P[-2]
        self.m = m

    @property
    def end_time(self) -> float:
        return self.t0 + self.duration

    def _phase(self, t):
        """Knot-unit progress u(t), u̇, ü."""
        t = np.asarray(t, float) - self.t0
        T, r, dt = self.duration, self.ramp, self.dt
        u = np.empty_like(t)
        ud = np.empty_like(t)
        udd = np.zeros_like(t)
        if r <= 0:
            u[:] = np.clip(t / dt, 0, self.U)
            ud[:] = np.where((t > 0) & (t < T), 1 / dt, 0.0)
            return u, ud, udd
        a = t < r
        b = t > T - r
        c = ~a & ~b
        f, F, df = _ramp(t[a] / r)
        u[a], ud[a], udd[a] = r / dt * F, f / dt, df / (dt * r)
        f, F, df = _ramp((T - t[b]) / r)
        u[b], ud[b], udd[b] = self.U - r / dt * F, f / dt, -df / (dt * r)
        u[c], ud[c] = 0.5 * r / dt + (t[c] - r) / dt, 1 / dt
        u = np.clip(u, 0, self.U)
        ud[t <= 0] = 0.0
        udd[t <= 0] = 0.0
        return u, ud, udd

    def progress(self, t) -> np.ndarray:
        """Knot-unit progress u(t) (n,) at times ``t``: knot i is passed at u = i.

        >>> PathReference([[0.0], [1.0], [2.0]], dt=1.0, ramp=0.0).progress([0.5, 9.0]).tolist()
        [0.5, 2.0]
        """
        return self._phase(np.atleast_1d(np.asarray(t, float)))[0]

    def sample(self, t):
        """p, v, a at times ``t`` (n,): each (n, d)."""
        t = np.atleast_1d(np.asarray(t, float))
        u, ud, udd = self._phase(t)
        i = np.minimum(np.floor(u).astype(int), self.U - 1)
        s = (u - i)[:, None]
        P0, P1, m0, m1 = self.P[i], self.P[i + 1], self.m[i], self.m[i + 1]
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
        e00, e10, e01, e11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
        p = h00 * P0 + h10 * m0 + h01 * P1 + h11 * m1
        dp = d00 * P0 + d10 * m0 + d01 * P1 + d11 * m1
        ddp = e00 * P0 + e10 * m0 + e01 * P1 + e11 * m1
        v = dp * ud[:, None]
        a = ddp * (ud * ud)[:, None] + dp * udd[:, None]
        return p, v, a
