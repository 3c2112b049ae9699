"""Calibrated uncertainty tubes: one meaning of "how far to trust a prediction" for every
predictor in p2a.

A predictor describes each predicted sample h by three scale-free numbers (:data:`FEATURES`),
all invariant under moving, turning and scaling the prompt:

* ``misfit`` — the alignment's residual: mean distance between the prompt and the matched
  demonstration prefix, over the prompt's path length (a prompt from another demonstration misfits more);
* ``spread`` — the model's own predictive spread at step h, over the prompt's path length:
  for GPs the predictive std propagated through the rollout (a linearised random walk of the
  per-step posterior variances — the error compounding the paper lists as future work); 0 for
  a replay, which has none;
* ``horizon`` — arc length predicted so far, over the prompt's path length.

The tube's scale is ``σ_h = P · exp(β · x_h)`` with x_h = [1, log(misfit + ε), log(spread + ε),
log(horizon + ε)], P the prompt's path length (so σ moves, turns and scales with the prompt). β is a least-
squares fit of log distance-to-truth on held-out demonstrations (not the fitted one), and the
half-width at a level is ``q(level) · σ_h``, where q is a split-conformal quantile of the
normalised distances on the same data, chosen so that both ways of reading coverage agree
with the level on average: each predicted sample within its half-width of the true path, and
each true sample within the half-width of some predicted sample. The calibration is stored
with the model (and its checkpoint); `experiments.calibrate` makes the bundled ones.

>>> cal = TubeCalibration("demo", np.array([-3.0, 0, 0, 0.5]), np.array([0.5, 0.95]),
...                       np.array([1.0, 2.0]))
>>> inputs = TubeInputs(path_length=0.2, misfit=0.01, spread=np.zeros(3),
...                     horizon=np.array([0.1, 0.5, 1.0]))
>>> cal.half_width(inputs, 0.95).shape
(3,)
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources

import numpy as np

FEATURES = ("misfit", "spread", "horizon")
EPS = {"misfit": 1e-4, "spread": 1e-3, "horizon": 1e-2}
N_COEF = 4   # intercept and the three logs
LEVEL_GRID = np.round(np.arange(0.05, 0.991, 0.01), 2)


@dataclass
class TubeInputs:
    """What a prediction knows about its own reliability. ``path_length``: the prompt's path
    length P (prompt units); ``misfit``: the alignment residual (scale-free scalar);
    ``spread`` (H,): the model's predictive std per sample over P; ``horizon`` (H,): arc
    length predicted so far over P."""

    path_length: float
    misfit: float
    spread: np.ndarray
    horizon: np.ndarray

    def design(self) -> np.ndarray:
        """The regression design (H, 4): [1, log misfit, log spread, log horizon]."""
        H = len(self.horizon)
        m = np.full(H, np.log(max(float(self.misfit), 0.0) + EPS["misfit"]))
        sp = np.log(np.maximum(np.asarray(self.spread, float), 0.0) + EPS["spread"])
        hz = np.log(np.maximum(np.asarray(self.horizon, float), 0.0) + EPS["horizon"])
        return np.stack([np.ones(H), m, sp, hz], axis=1).reshape(H, N_COEF)

    def sliced(self, n: int) -> TubeInputs:
        return TubeInputs(self.path_length, self.misfit, self.spread[:n], self.horizon[:n])

    @classmethod
    def build(cls, prompt: np.ndarray, positions: np.ndarray, misfit: float,
              spread_abs: np.ndarray) -> TubeInputs:
        """From the prompt (k, d), the predicted positions (H, d), the alignment residual and
        the model's absolute predictive std per sample (H,) in prompt units."""
        from p2a.geometry.paths import arc_length, path_length

        P = max(path_length(prompt), 1e-300)
        path = np.vstack([prompt[-1:], positions]) if len(positions) else prompt[-1:]
        horizon = arc_length(path)[1:] / P
        return cls(P, float(misfit), np.asarray(spread_abs, float).reshape(-1) / P, horizon)


@dataclass
class TubeCalibration:
    """Maps :class:`TubeInputs` to half-widths: ``coef`` (4,) of the log-scale model,
    ``levels`` (L,) nominal coverages with their conformal ``quantiles`` (L,); ``name`` and
    ``info`` say what it was calibrated on (see the module docstring)."""

    name: str
    coef: np.ndarray
    levels: np.ndarray
    quantiles: np.ndarray
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        self.coef = np.asarray(self.coef, float).reshape(-1)
        if len(self.coef) != N_COEF:
            raise ValueError(f"calibration needs {N_COEF} coefficients, got {len(self.coef)}")
        self.levels = np.asarray(self.levels, float).reshape(-1)
        self.quantiles = np.asarray(self.quantiles, float).reshape(-1)
        if len(self.levels) != len(self.quantiles) or len(self.levels) == 0:
            raise ValueError("calibration levels and quantiles must be non-empty and of equal length")
        if not (np.all(np.isfinite(self.coef)) and np.all(np.isfinite(self.quantiles))):
            raise ValueError("calibration holds NaN or inf")

    def sigma(self, inputs: TubeInputs) -> np.ndarray:
        """The tube's scale σ_h (H,) in prompt units."""
        if len(inputs.horizon) == 0:
            return np.zeros(0)
        return inputs.path_length * np.exp(inputs.design() @ self.coef)

    def quantile(self, level: float) -> float:
        level = float(level)
        if not 0.0 < level < 1.0:
            raise ValueError(f"tube level must be in (0, 1), got {level!r}")
        lo, hi = self.levels[0], self.levels[-1]
        if not lo <= level <= hi:
            raise ValueError(f"tube level {level} is outside the calibrated range [{lo}, {hi}]")
        return float(np.interp(level, self.levels, self.quantiles))

    def half_width(self, inputs: TubeInputs, level: float = 0.95) -> np.ndarray:
        return self.quantile(level) * self.sigma(inputs)

    def to_dict(self) -> dict:
        return {"name": self.name, "coef": [float(v) for v in self.coef],
                "levels": [float(v) for v in self.levels],
                "quantiles": [float(v) for v in self.quantiles], "info": dict(self.info)}

    @classmethod
    def from_dict(cls, d: dict) -> TubeCalibration:
        try:
            return cls(str(d["name"]), d["coef"], d["levels"], d["quantiles"], dict(d.get("info", {})))
        except (KeyError, TypeError) as exc:
            raise ValueError(f"not a tube calibration: {exc!r}") from None


def load_calibration(spec) -> TubeCalibration:
    """A calibration from a bundled name (``p2a/_calibration/<name>.json``), a dict (as
    from :meth:`TubeCalibration.to_dict`) or a :class:`TubeCalibration`."""
    if isinstance(spec, TubeCalibration):
        return spec
    if isinstance(spec, dict):
        return TubeCalibration.from_dict(spec)
    if isinstance(spec, str):
        try:
            text = resources.files("p2a._calibration").joinpath(f"{spec}.json").read_text()
        except (FileNotFoundError, ModuleNotFoundError):
            raise ValueError(f"no bundled tube calibration named {spec!r}; known: "
                             f"{bundled_calibrations()}") from None
        return TubeCalibration.from_dict(json.loads(text))
    raise ValueError(f"calibration must be a bundled name, a dict or a TubeCalibration, got {spec!r}")


def bundled_calibrations() -> list[str]:
    try:
        return sorted(p.name[:-5] for p in resources.files("p2a._calibration").iterdir()
                      if p.name.endswith(".json"))
    except ModuleNotFoundError:
        return []


# ------------------------------------------------------------------------------ measuring
def _point_to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance from each of ``points`` (n, d) to the polyline ``line`` (m, d)."""
    if len(line) == 1:
        return np.linalg.norm(points - line[0], axis=1)
    a, b = line[:-1], line[1:]
    ab = b - a
    denom = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    t = np.clip(np.einsum("nij,ij->ni", points[:, None, :] - a[None], ab) / denom, 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1)


def scores(positions: np.ndarray, sigma: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Normalised distances of one prediction, both ways: ``a`` (H,) each predicted sample's
    distance to the true path over its σ; ``b`` (n,) for each true sample, the smallest
    distance-over-σ to any predicted sample (inf when nothing was predicted)."""
    positions = np.asarray(positions, float)
    truth = np.asarray(truth, float)
    if len(positions) == 0:
        return np.zeros(0), np.full(len(truth), np.inf)
    sig = np.maximum(sigma, 1e-300)
    a = _point_to_polyline(positions, truth) / sig
    d = np.linalg.norm(truth[:, None, :] - positions[None, :, :], axis=2) / sig[None, :]
    return a, d.min(axis=1)


def coverage(a: np.ndarray, b: np.ndarray, q: float) -> tuple[float, float]:
    """Fractions of predicted samples (``a``) and of true samples (``b``) inside q·σ."""
    return (float(np.mean(a <= q)) if len(a) else float("nan"),
            float(np.mean(b <= q)) if len(b) else float("nan"))


def fit_calibration(records: list[dict], name: str, info: dict | None = None) -> TubeCalibration:
    """Fit a calibration on held-out ``records``: each a dict with ``inputs``
    (:class:`TubeInputs`), ``positions`` (H, d) and ``truth`` (n, d), prompt frame."""
    X, y = [], []
    for r in records:
        inp, pos = r["inputs"], np.asarray(r["positions"], float)
        if len(pos) == 0:
            continue
        dist = _point_to_polyline(pos, np.asarray(r["truth"], float))
        X.append(inp.design())
        y.append(np.log(np.maximum(dist, 1e-9 * inp.path_length) / inp.path_length))
    if not X:
        raise ValueError("no non-empty predictions to calibrate on")
    X, y = np.concatenate(X), np.concatenate(y)
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    cal = TubeCalibration(name, coef, [0.5], [1.0])  # σ only, for the scores
    A, B = [], []
    for r in records:
        a, b = scores(r["positions"], cal.sigma(r["inputs"]), r["truth"])
        A.append(a)
        B.append(b)
    A, B = np.concatenate(A), np.concatenate(B)
    qs = []
    for level in LEVEL_GRID:
        lo, hi = 0.0, float(np.nanmax(np.concatenate([A, B[np.isfinite(B)]])) + 1.0)
        for _ in range(60):  # bisection: mean of the two coverages = level
            mid = 0.5 * (lo + hi)
            if np.mean(coverage(A, B, mid)) < level:
                lo = mid
            else:
                hi = mid
        qs.append(hi)
    qs = np.maximum.accumulate(np.asarray(qs))
    return TubeCalibration(name, coef, LEVEL_GRID, qs, {"samples_a": int(len(A)),
                                                        "samples_b": int(len(B)), **(info or {})})


__all__ = ["FEATURES", "TubeInputs", "TubeCalibration", "load_calibration",
           "bundled_calibrations", "scores", "coverage", "fit_calibration"]
