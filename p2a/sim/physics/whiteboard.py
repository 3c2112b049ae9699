"""The task side: a horizontal whiteboard, its frame, workspace, and the ink on it."""

from __future__ import annotations

import math
import operator

import numpy as np

from p2a.sim.physics.pybullet_adapter import PyBullet

__all__ = ["Whiteboard", "Ink", "distance_to_polyline"]


class Whiteboard:
    """A horizontal board; drawing coordinates ``(u, v)`` are metres on its surface.

    The board frame has its origin at the centre of the writing surface, ``u`` along world
    +y, ``v`` along world −x (the view of someone facing the robot across the board) and
    the normal ``n`` = world +z. Board points are ``(u, v, h)`` with ``h`` the height above
    the surface. The board has no collision shape: the pen touches it when its tip is within
    ``touch_tolerance`` of the surface (contact is geometric, not physical).

    Args:
        sim: adapter to build the visual board in (None: geometry only).
        centre: world position of the centre of the writing surface, (3,).
        size: (width along u, depth along v), m.
        margin: keep targets this far inside the edges, m.
        touch_tolerance: |h| below which the pen inks, m.

    Example:
        >>> board = Whiteboard(centre=(0.5, 0.0, 0.15))
        >>> board.to_world([[0.0, 0.0]]).round(3).tolist()
        [[0.5, 0.0, 0.15]]
        >>> uv, n = board.clip([[1.0, 0.0]]); n
        1
    """

    def __init__(self, sim: PyBullet | None = None, centre=(0.5, 0.0, 0.15), size=(0.6, 0.4),
                 margin: float = 0.02, touch_tolerance: float = 1e-3,
                 thickness: float = 0.02) -> None:
        self.centre = np.asarray(centre, float)
        self.size = np.asarray(size, float)
        self.margin = float(margin)
        self.touch_tolerance = float(touch_tolerance)
        # columns: u, v, n in world coordinates
        self.R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        self.half = self.size / 2.0 - self.margin
        if np.any(self.half <= 0):
            raise ValueError("board margin leaves no workspace")
        if sim is not None:
            half = [self.size[1] / 2, self.size[0] / 2, thickness / 2]  # world x, y, z
            sim.create_box(half, self.centre - [0, 0, thickness / 2], rgba=(0.96, 0.96, 0.93, 1))

    @property
    def pen_orientation(self) -> np.ndarray:
        """Desired pen orientation (3, 3): the pen (hand z) points into the board."""
        return np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])

    def to_world(self, uv, height=0.0) -> np.ndarray:
        """Board points (N, 2) or (N, 3) (u, v[, h]) → world (N, 3); ``height`` if no h."""
        uv = np.atleast_2d(np.asarray(uv, float))
        if uv.shape[1] == 2:
            uv = np.column_stack([uv, np.full(len(uv), float(height))])
        return self.centre + uv @ self.R.T

    def vec_to_world(self, d) -> np.ndarray:
        """Board vectors (N, 3) (velocities, accelerations) → world (N, 3)."""
        return np.atleast_2d(np.asarray(d, float)) @ self.R.T

    def to_board(self, p) -> np.ndarray:
        """World points (N, 3) or (3,) → board (u, v, h), same leading shape."""
        p = np.asarray(p, float)
        return (p - self.centre) @ self.R

    def in_workspace(self, uv) -> np.ndarray:
        """Whether board points (N, 2) lie inside the drawable area (bool (N,))."""
        uv = np.atleast_2d(np.asarray(uv, float))[:, :2]
        return np.all(np.abs(uv) <= self.half + 1e-12, axis=1)

    def clip(self, uv) -> tuple[np.ndarray, int]:
        """Clip board points (N, 2) into the workspace; returns (clipped, how many moved)."""
        uv = np.atleast_2d(np.asarray(uv, float)).copy()
        inside = self.in_workspace(uv)
        uv[:, :2] = np.clip(uv[:, :2], -self.half, self.half)
        return uv, int(np.count_nonzero(~inside))

    def touching(self, p_world) -> bool:
        """Whether a world point (3,) is on the surface within the touch tolerance."""
        h = float((np.asarray(p_world) - self.centre) @ self.R[:, 2])
        return abs(h) <= self.touch_tolerance


class Ink:
    """Pen-tip path while it touches the board, per phase, as board (u, v) strokes.

    Points closer than ``spacing`` to the previous ink point are skipped, so the ink is
    sampled by arc length (a mean over ink points is a mean along the drawn path).

    Example:
        >>> board = Whiteboard()
        >>> ink = Ink(board)
        >>> ink.record(board.to_world([[0.0, 0.0]])[0], "prompt")
        >>> ink.record(board.to_world([[0.01, 0.0]])[0], "prompt")
        >>> ink.points("prompt").shape
        (2, 2)
    """

    def __init__(self, board: Whiteboard, spacing: float = 2e-4, sim: PyBullet | None = None,
                 colours: dict | None = None) -> None:
        self.board = board
        self.spacing = float(spacing)
        self.sim = sim
        self.colours = colours or {}
        self._strokes: dict[str, list[list[tuple]]] = {}   # board (u, v) per ink point
        self._last: tuple | None = None
        self._line_from: np.ndarray | None = None
        self.gui_spacing = 2e-3
        self._phase: str | None = None
        self._centre = board.centre.tolist()
        self._axes = board.R.tolist()   # rows: world x, y, z; columns: board u, v, normal

    def record(self, p_world, phase: str) -> None:
        """Add the pen tip (3,) world position if it touches the board (called at 1 kHz)."""
        b = self.board
        # three 3-vectors: Python floats (one conversion) are cheaper than NumPy calls here
        x, y, z = map(operator.sub, np.asarray(p_world, float).tolist(), self._centre)
        (ux, vx, nx), (uy, vy, ny), (uz, vz, nz) = self._axes
        if abs(x * nx + y * ny + z * nz) > b.touch_tolerance:
            self._last = None
            return
        uv = (x * ux + y * uy + z * uz, x * vx + y * vy + z * vz)
        new_stroke = self._last is None or phase != self._phase
        if not new_stroke and math.hypot(uv[0] - self._last[0], uv[1] - self._last[1]) < self.spacing:
            return
        strokes = self._strokes.setdefault(phase, [])
        if new_stroke:
            strokes.append([])
            self._line_from = np.array(p_world)
        elif self.sim is not None and self.sim.gui and \
                np.linalg.norm(p_world - self._line_from) >= self.gui_spacing:
            # GUI debug lines are slow: draw the live ink in segments of gui_spacing
            self.sim.draw_line(self._line_from, p_world, self.colours.get(phase, (0, 0, 1)))
            self._line_from = np.array(p_world)
        strokes[-1].append(uv)
        self._last, self._phase = uv, phase

    @property
    def phases(self) -> list[str]:
        return list(self._strokes)

    def strokes(self, phase: str) -> list[np.ndarray]:
        """Strokes of one phase, each (n, 2)."""
        return [np.array(s) for s in self._strokes.get(phase, []) if s]

    def points(self, *phases: str) -> np.ndarray:
        """All ink points (N, 2) of the given phases (all phases if none given)."""
        phases = phases or tuple(self._strokes)
        pts = [np.array(s) for ph in phases for s in self._strokes.get(ph, []) if s]
        return np.concatenate(pts) if pts else np.zeros((0, 2))


def distance_to_polyline(points, polyline) -> np.ndarray:
    """Distance (N,) from each point (N, 2) to the nearest segment of a polyline (K, 2).

    Example:
        >>> distance_to_polyline([[0.5, 1.0]], [[0.0, 0.0], [1.0, 0.0]]).tolist()
        [1.0]
    """
    P = np.atleast_2d(np.asarray(points, float))
    L = np.atleast_2d(np.asarray(polyline, float))
    if len(L) == 1:
        return np.linalg.norm(P - L[0], axis=1)
    A, B = L[:-1], L[1:]
    AB = B - A
    out = np.empty(len(P))
    for s in range(0, len(P), 2048):  # chunks keep memory small
        Q = P[s:s + 2048, None, :]
        t = np.clip(((Q - A) * AB).sum(-1) / np.maximum((AB * AB).sum(-1), 1e-30), 0.0, 1.0)
        d = np.linalg.norm(Q - (A + t[..., None] * AB), axis=-1)
        out[s:s + 2048] = d.min(axis=1)
    return out
