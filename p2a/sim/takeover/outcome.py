"""How a takeover ended, told honestly: the goals, the ink coverage of the intended
continuation, and the verdict ``completed`` / ``held`` / ``aborted`` with its reason.

* ``completed`` — the continuation was executed to its end and every goal was met.
* ``held`` — the arm stopped safely and holds, without a verified completion: the path was
  refused or cut short (off the board, unreachable, the tube too wide), no skill was
  recognisable, the link was lost before anything could be done, or a goal was missed.
* ``aborted`` — a fault stopped the run: a safety reflex (sustained torque saturation), a
  corrupt checkpoint, data the library refused.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["Goals", "Stop", "Verdict", "judge", "ink_coverage", "takeover_index", "OUTCOMES"]

OUTCOMES = ("completed", "held", "aborted")


@dataclass   # not frozen: it is also the goals' Hydra schema (p2a.sim.takeover.settings.store_schemas)
class Goals:
    """What a takeover must achieve to be ``completed`` (a goal set to None is not judged).

    Example:
        >>> Goals().missed({"ink_error_mm": 8.44, "ink_coverage": 0.99})
        ['ink error 8.44 mm > 5 mm']
        >>> Goals().missed({"stray_ink_mm": 0.2, "continuation_stroke_coverage": [None, 0.4]})
        ['stroke 2 of 2 coverage 0.40 < 0.95']
    """

    ink_error_mm: float | None = 5.0         # mean distance of the ink to the intended shape
    path_error_mm: float | None = 5.0        # spatial: the pen's trace to the intended path
    tracking_rms_mm: float | None = 2.0      # pen tip vs commanded path, autonomous part
    takeover_latency_ms: float | None = 50.0  # watchdog / release → first autonomous motion
    ink_coverage: float | None = 0.95        # share of the intended continuation inked (or
                                             # traced, spatial)
    coverage_tolerance_mm: float = 2.0       # "inked": ink within this distance
    stray_ink_mm: float | None = 1.0         # several strokes: ink laid while the pen should
                                             # be up (each stroke's coverage: ink_coverage)

    @classmethod
    def from_config(cls, cfg) -> Goals:
        cfg = dict(cfg or {})
        unknown = sorted(set(cfg) - set(cls.__dataclass_fields__))
        if unknown:
            raise ValueError(f"unknown goals {unknown}")
        return cls(**cfg)

    def as_dict(self) -> dict:
        return asdict(self)

    def missed(self, metrics: dict) -> list[str]:
        """One phrase per goal missed; metrics that are None (not applicable) are skipped."""
        out = []
        for key, label, unit in (("ink_error_mm", "ink error", "mm"),
                                 ("path_error_mm", "path error", "mm"),
                                 ("tracking_rms_mm", "tracking", "mm RMS"),
                                 ("takeover_latency_ms", "takeover latency", "ms"),
                                 ("stray_ink_mm", "stray ink", "mm")):
            limit, v = getattr(self, key), metrics.get(key)
            if limit is None or v is None:
                continue
            if not np.isfinite(v):
                out.append(f"{label} not measured")
            elif v > limit:
                out.append(f"{label} {v:.2f} {unit} > {limit:g} {unit}")
        for key in ("ink_coverage", "path_coverage"):   # the ink's, or a spatial trace's
            limit, v = self.ink_coverage, metrics.get(key)
            if limit is not None and v is not None and not v >= limit:
                out.append(f"coverage {v:.2f} < {limit:g}")
        out += self._strokes_missed(metrics.get("continuation_stroke_coverage"))
        if metrics.get("takeover_true") is False:
            out.append("takeover on a false alarm (the link was up)")
        return out


    def _strokes_missed(self, coverage) -> list[str]:
        """A drawing of several strokes is complete only when every stroke the continuation
        has a part of (``coverage``: per stroke, None before the takeover) is inked."""
        limit = self.ink_coverage
        if limit is None or not coverage:
            return []
        n = len(coverage)
        return [f"stroke {i + 1} of {n} coverage {c:.2f} < {limit:g}"
                for i, c in enumerate(coverage) if c is not None and not c >= limit]


@dataclass(frozen=True)
class Stop:
    """Why a scenario ended: ``kind`` ``"done"`` (the path ran to its end), ``"held"`` or
    ``"aborted"``, and a one-line ``reason``."""

    kind: str
    reason: str

    def __post_init__(self):
        if self.kind not in ("done", "held", "aborted"):
            raise ValueError(f"stop kind must be done, held or aborted, got {self.kind!r}")
        if "\n" in self.reason:
            raise ValueError("a stop reason is one line")


@dataclass(frozen=True)
class Verdict:
    """The outcome (one of :data:`OUTCOMES`), its one-line reason and the goals missed."""

    outcome: str
    reason: str
    missed: list = field(default_factory=list)


def judge(stop: Stop, metrics: dict, goals: Goals) -> Verdict:
    """A run is ``completed`` only if its path ran to the end and no goal was missed.

    Example:
        >>> judge(Stop("done", "executed the whole continuation"), {"ink_error_mm": 8.4},
        ...       Goals()).outcome
        'held'
    """
    missed = goals.missed(metrics)
    if stop.kind == "aborted":
        return Verdict("aborted", stop.reason, missed)
    if stop.kind == "held":
        return Verdict("held", stop.reason, missed)
    if missed:
        return Verdict("held", f"{stop.reason}; missed: {'; '.join(missed)}", missed)
    return Verdict("completed", stop.reason, missed)


def _resample(path: np.ndarray, spacing: float) -> np.ndarray:
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return path[:1]
    at = np.linspace(0.0, s[-1], max(int(np.ceil(s[-1] / spacing)) + 1, 2))
    return np.column_stack([np.interp(at, s, path[:, j]) for j in range(path.shape[1])])


def ink_coverage(ink, path, tolerance: float = 2e-3, spacing: float = 5e-4) -> float:
    """Share of a path (K, d), sampled every ``spacing`` m of arc, with ink (N, d) within
    ``tolerance`` m. A path without length is covered if its point is.

    Example:
        >>> line = [[0.0, 0.0], [0.1, 0.0]]
        >>> round(ink_coverage([[x, 0.001] for x in np.linspace(0, 0.05, 200)], line), 2)
        0.52
    """
    path = np.atleast_2d(np.asarray(path, float))
    ink = np.asarray(ink, float).reshape(-1, path.shape[1])
    if len(ink) == 0 or len(path) == 0:
        return 0.0
    pts = _resample(path, spacing)
    d, _ = cKDTree(ink).query(pts, distance_upper_bound=tolerance * (1 + 1e-9))
    return float(np.mean(np.isfinite(d)))


def takeover_index(intended, point, hint: int, window: int = 30) -> int:
    """Index of the intended shape's sample (K, d) nearest ``point`` (d,), searched within
    ``window`` samples of ``hint`` (where the operator had got to), so that a shape crossing
    itself is not matched at the wrong pass.

    Example:
        >>> takeover_index([[0, 0], [1, 0], [2, 0], [1, 0.01]], [1, 0], hint=3, window=1)
        3
    """
    P = np.atleast_2d(np.asarray(intended, float))
    lo, hi = max(0, int(hint) - window), min(len(P), int(hint) + window + 1)
    if lo >= hi:
        lo, hi = 0, len(P)
    d = np.linalg.norm(P[lo:hi] - np.asarray(point, float)[:P.shape[1]], axis=1)
    return lo + int(np.argmin(d))
