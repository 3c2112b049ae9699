"""The tube gates the robot: where a prediction's calibrated tube grows wide compared with the
skill, the arm slows down, and where it grows too wide the arm holds.

The skill's size is the bounding-box diagonal of its demonstration times the scale the
alignment found, i.e. how large the skill is on the board (prompt units, metres). With
f_h = half-width_h / size for the predicted samples h (the 95 % tube by default):

* f_h ≤ ``slow_fraction``: full speed;
* ``slow_fraction`` < f_h ≤ ``max_fraction``: the speed falls linearly to ``min_speed``;
* the first h with f_h > ``max_fraction``: the arm holds before it — it never draws past the
  point where it stops trusting itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Gate", "GateDecision", "skill_size", "retime", "retime_progress"]


def skill_size(demo, scale: float) -> float:
    """Bounding-box diagonal of a demonstration (T, 2) (or a drawing's samples) times the
    alignment's scale.

    Example:
        >>> skill_size([[0.0, 0.0], [0.03, 0.04]], scale=2.0)
        0.1
    """
    d = np.asarray(getattr(demo, "points", demo), float)    # a Drawing: all its strokes
    return float(np.linalg.norm(np.ptp(d, axis=0))) * float(scale)


@dataclass(frozen=True)
class GateDecision:
    """What the gate allows: the first ``executable`` predicted samples, each at ``speed``
    (executable,) ∈ (0, 1]; ``fraction`` (H,) the tube's half-width over the skill's size;
    ``reason`` one line ("" when the gate did nothing)."""

    executable: int
    speed: np.ndarray
    fraction: np.ndarray
    reason: str

    @property
    def held(self) -> bool:
        """The gate cut the prediction short."""
        return self.executable < len(self.fraction)

    @property
    def slowed(self) -> int:
        return int(np.count_nonzero(self.speed < 1.0))


@dataclass(frozen=True)
class Gate:
    """Speed and stop from a prediction's tube (see the module docstring).

    Example:
        >>> g = Gate(level=0.95, slow_fraction=0.1, max_fraction=0.3, min_speed=0.25)
        >>> d = g.decide(np.array([0.01, 0.02, 0.04, 0.07]), size=0.2)
        >>> d.executable, d.speed.round(3).tolist()
        (3, [1.0, 1.0, 0.625])
    """

    level: float = 0.95
    slow_fraction: float = 0.15
    max_fraction: float = 0.3
    min_speed: float = 0.3

    def __post_init__(self):
        if not 0.0 < self.level < 1.0:
            raise ValueError(f"gate level must be in (0, 1), got {self.level!r}")
        if not 0.0 < self.slow_fraction <= self.max_fraction:
            raise ValueError("gate needs 0 < slow_fraction <= max_fraction")
        if not 0.0 < self.min_speed <= 1.0:
            raise ValueError("gate min_speed must be in (0, 1]")

    def decide(self, tube, size: float) -> GateDecision:
        """Gate half-widths ``tube`` (H,) of a skill of ``size`` (both prompt units)."""
        f = np.asarray(tube, float) / max(float(size), 1e-12)
        over = np.nonzero(~(f <= self.max_fraction))[0]      # NaN counts as too wide
        n = int(over[0]) if len(over) else len(f)
        span = self.max_fraction - self.slow_fraction
        x = np.clip((f[:n] - self.slow_fraction) / span, 0.0, 1.0) if span > 0 else \
            (f[:n] > self.slow_fraction).astype(float)
        speed = 1.0 - (1.0 - self.min_speed) * x
        pct = f"{100 * self.level:g} %"
        if n < len(f):
            reason = (f"the {pct} tube's half-width reaches {100 * f[n]:.0f} % of the skill's "
                      f"size ({f[n] * size * 1e3:.1f} of {size * 1e3:.0f} mm; the limit is "
                      f"{100 * self.max_fraction:g} %) at predicted sample {n} of {len(f)}")
        elif np.any(speed < 1.0):
            reason = (f"slowed {int(np.count_nonzero(speed < 1.0))} samples where the {pct} "
                      f"tube's half-width exceeded {100 * self.slow_fraction:g} % of the skill's "
                      "size")
        else:
            reason = ""
        return GateDecision(n, speed, f, reason)


def retime(knots, speed, dt: float) -> np.ndarray:
    """Knots (K, d) traversed one per ``dt`` → knots one per ``dt`` along the same polyline,
    segment i (knot i → i + 1) taking ``dt / speed[i]`` (speed (K − 1,) ∈ (0, 1]).

    Example:
        >>> retime([[0.0], [1.0], [2.0]], [1.0, 0.5], 1.0).ravel().tolist()
        [0.0, 1.0, 1.5, 2.0]
    """
    K = np.atleast_2d(np.asarray(knots, float))
    s = np.asarray(speed, float)
    if len(K) < 2 or np.all(s >= 1.0):
        return K
    u = retime_progress(s, dt)
    i = np.minimum(u.astype(int), len(K) - 2)
    w = (u - i)[:, None]
    return (1 - w) * K[i] + w * K[i + 1]


def retime_progress(speed, dt: float) -> np.ndarray:
    """Where each knot of :func:`retime`'s output lies on the input knots (knot units): knots
    traversed one per ``dt`` with segment i taking ``dt / speed[i]`` (speed (K − 1,)).

    Example:
        >>> retime_progress([1.0, 0.5], 1.0).tolist()
        [0.0, 1.0, 1.5, 2.0]
    """
    s = np.asarray(speed, float)
    if np.all(s >= 1.0):
        return np.arange(len(s) + 1, dtype=float)
    t = np.concatenate([[0.0], np.cumsum(dt / s)])
    n = int(np.ceil(t[-1] / dt - 1e-9))
    at = np.minimum(np.arange(n + 1) * dt, t[-1])
    return np.interp(at, t, np.arange(len(s) + 1))
