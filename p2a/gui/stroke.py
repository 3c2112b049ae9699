"""A stroke drawn with the mouse, resampled with the pen speed to the fixed input rate."""

from __future__ import annotations

import numpy as np

from p2a.datasets.demos import resample


class Stroke:
    """Raw mouse samples of one stroke (``kind`` ``"demo"`` or ``"prompt"``).

    ``points(pen_speed, dt)`` gives the stroke as a trajectory: samples ``pen_speed*dt`` apart
    along the drawn polyline, i.e. what a pen moving at ``pen_speed`` would give at ``1/dt`` Hz.

    >>> s = Stroke("prompt", [(0, 0), (0.01, 0)])
    >>> s.points(pen_speed=0.02, dt=0.05).shape
    (11, 2)
    """

    def __init__(self, kind: str, raw=()):
        self.kind = kind
        self.raw: list[tuple[float, float]] = []
        for x, y in raw:
            self.add(x, y)

    def add(self, x, y) -> bool:
        """Append a mouse sample; repeated or non-finite ones are ignored. True if added."""
        if x is None or y is None or not (np.isfinite(x) and np.isfinite(y)):
            return False
        p = (float(x), float(y))
        if self.raw and self.raw[-1] == p:
            return False
        self.raw.append(p)
        return True

    @property
    def raw_array(self) -> np.ndarray:
        """The mouse samples as ``(N, 2)``."""
        return np.asarray(self.raw, dtype=np.float64).reshape(-1, 2)

    def points(self, pen_speed: float, dt: float) -> np.ndarray:
        """The stroke resampled by arc length, ``(T, 2)`` (fewer than 2 rows for a dot)."""
        if len(self.raw) < 2:
            return self.raw_array
        return resample(self.raw_array, pen_speed=pen_speed, dt=dt)

    def __len__(self) -> int:
        return len(self.raw)
