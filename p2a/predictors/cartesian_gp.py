"""The paper's "exact GP" peer over absolute positions: :class:`CartesianGP`.
"""

from __future__ import annotations

import numpy as np

from p2a.config import plain
from p2a.geometry.similarity import Similarity
from p2a.gp.model_set import GPModelSet
from p2a.prediction import Prediction
from p2a.uncertainty import TubeInputs, load_calibration
from p2a.validation import as_trajectory, positive, positive_int, require_moving


class CartesianGP:
    """Exact GP on absolute Cartesian windows (the paper's baseline).

    The paper's hyperparameters: ℓ = 1, σf² = 1, σn² = 0.01, fixed. The paper's ℓ = 1 was in
    GUI pixels; on positions in metres it spans about five boards, so the GP is nearly linear
    in its window and cannot reproduce even the unmoved demonstration closely (measured: 36 mm
    mean error on the alpha from a half prompt; 0.7 mm with ℓ = 0.1 m). On the cross-demo
    LASA benchmark it is nevertheless the *stronger* peer (test half, f = 0.3 / 0.5: median
    shape error 0.590 / 0.733 with ℓ = 1 against 0.690 / 0.886 with ℓ = 0.1, which blows up
    in 34 % of cases), so ℓ = 1 is the default and what the benchmark runs; pass
    ``lengthscale=0.1`` for the metre-scaled variant.

    Stops when the prediction comes within ``stop_tolerance`` × (the demo's extent) of the
    demo's final point (in absolute coordinates: this model knows no transform), or after
    ``max_steps`` (default ``max_steps_factor`` × demo length).

    >>> from p2a.datasets.demos import load_demo
    >>> demo = load_demo("s")
    >>> pred = CartesianGP(window=10).fit(demo).predict(demo[:60] + 0.05, max_steps=20)
    >>> pred.positions.shape, pred.std.shape
    ((20, 2), (20, 2))
    """

    def __init__(self, window: int = 10, kernel="rbf", lengthscale: float = 1.0,
                 outputscale: float = 1.0, noise: float = 0.01, train=False,
                 stop_tolerance: float = 0.05, max_steps_factor: float = 1.5,
                 calibration="cartesian_gp"):
        self.window = positive_int(window, "window")
        self.calibration = load_calibration(plain(calibration))
        self.gp_settings = dict(kernel=kernel, lengthscale=lengthscale, outputscale=outputscale,
                                noise=noise, train=train)
        GPModelSet(**self.gp_settings)  # validate now
        self.stop_tolerance = positive(stop_tolerance, "stop_tolerance")
        self.max_steps_factor = positive(max_steps_factor, "max_steps_factor")
        self.demo = None

    def fit(self, demo) -> CartesianGP:
        demo = as_trajectory(demo, "demonstration", min_len=1)
        w = self.window
        if len(demo) < w + 2:
            raise ValueError(f"demonstration too short: {len(demo)} samples, window={w} needs "
                             f"at least {w + 2}")
        require_moving(demo, "demonstration")
        idx = np.arange(len(demo) - w)[:, None] + np.arange(w)[None, :]
        X = demo[idx].reshape(len(idx), demo.shape[1] * w)
        gp = GPModelSet(**self.gp_settings).fit(X, demo[w:])
        self.demo, self.gp = demo, gp
        return self

    def predict(self, prompt, max_steps: int | None = None, stop: bool = True) -> Prediction:
        if self.demo is None:
            raise ValueError("CartesianGP is not fitted: call fit(demo) first")
        d = self.demo.shape[1]
        prompt = as_trajectory(prompt, "prompt", min_len=1, dim=d)
        if len(prompt) < self.window:
            raise ValueError(f"prompt too short: {len(prompt)} samples, window={self.window}")
        require_moving(prompt, "prompt")
        if max_steps is None:
            max_steps = int(np.ceil(self.max_steps_factor * len(self.demo)))
        max_steps = positive_int(max_steps, "max_steps")
        end = self.demo[-1]
        extent = float(np.ptp(self.demo, axis=0).max())
        delta = self.stop_tolerance * extent
        armed = bool(np.any(np.linalg.norm(prompt - end, axis=1) > 2 * delta))
        hist = list(prompt[-self.window:])
        out, stds, reason = [], [], "max_steps"
        for _ in range(max_steps):
            mean, var = self.gp.predict(np.asarray(hist[-self.window:]).reshape(1, -1))
            hist.append(mean[0])
            out.append(mean[0])
            stds.append(np.sqrt(var[0]))
            e_d = float(np.hypot.reduce(mean[0] - end))
            armed = armed or e_d > 2 * delta
            if stop and armed and e_d <= delta:
                reason = "converged"
                break
        std = np.asarray(stds).reshape(-1, d)
        positions = np.asarray(out).reshape(-1, d)
        # no alignment, so no misfit; the spread is the per-step std as a random walk
        spread = np.sqrt(np.cumsum(np.sum(std ** 2, axis=1)))
        return Prediction(positions, std, reason, Similarity.identity(d), {"alignment": "none"},
                          TubeInputs.build(prompt, positions, 0.0, spread), self.calibration)
