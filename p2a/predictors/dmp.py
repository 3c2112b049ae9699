"""A dynamical-movement-primitive peer for the benchmark (movement_primitives' ``DMP``).

The DMP is fitted on the reference demonstration (one DMP of the demo's dimension d = 2 or
3, ``imitate`` on the demo's samples at the nominal period ``dt``). To complete a prompt it is
restarted *mid-motion*:

* state: position = the prompt's last sample, velocity = the mean of its last
  ``velocity_window`` finite differences;
* phase: the canonical system is started at time ``t0`` -- ``phase="time"`` (default) takes
  ``t0 = (k - 1) dt`` for a prompt of ``k`` samples, i.e. it assumes the prompt is drawn at
  the demonstration's tempo; ``phase="arclength"`` instead finds the demo sample whose arc
  length equals the prompt's, divided by a scale estimated from the oracle goal
  (``|goal - prompt[0]| / |demo[-1] - demo[0]|``);
* goal: **the true end point of the target** (``goal=`` argument to :meth:`predict`). No other
  method gets it: this is an oracle advantage, flagged in every table.

It then integrates until the demonstration's execution time (``n_demo - k`` steps, or
``max_steps`` if smaller). movement_primitives' DMP adds the learnt forcing term unscaled and
unrotated (no ``g - y0`` amplitude scaling), so it is translation-invariant but not rotation- or
scale-invariant: the goal attractor is what bends it onto a moved target.

Example::

    >>> import numpy as np
    >>> from p2a.predictors.dmp import DMPPeer
    >>> t = np.linspace(0, np.pi, 100)
    >>> demo = np.column_stack([np.cos(t), np.sin(t)]) * 0.1
    >>> pred = DMPPeer().fit(demo).predict(demo[:40], goal=demo[-1])
    >>> pred.positions.shape
    (60, 2)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from p2a.geometry.paths import arc_length
from p2a.geometry.similarity import Similarity
from p2a.prediction import Prediction
from p2a.validation import as_trajectory


@dataclass
class PeerPrediction:
    """The fields of :class:`p2a.Prediction` the benchmark reads. :meth:`DMPPeer.predict`
    returns a full :class:`~p2a.prediction.Prediction` now; this stays for one release for
    code that built these itself.

    >>> PeerPrediction(np.zeros((2, 2)), np.zeros((2, 2))).position_std
    array([0., 0.])
    """

    positions: np.ndarray
    std: np.ndarray
    stop_reason: str = "max_steps"
    transform: object = None
    info: dict = field(default_factory=dict)

    @property
    def position_std(self) -> np.ndarray:
        return np.zeros(len(self.positions))


class DMPPeer:
    """DMP completion with the oracle goal. ``fit(demo)``, then ``predict(prompt, goal=...)``.

    A :class:`~p2a.predictors.base.Predictor` whose ``predict`` also takes the keyword
    ``goal=`` (d,), the target's true end point, and raises ``ValueError`` without it
    (``uses_oracle_goal``: the benchmark passes it for methods with ``oracle_goal: true``). Its
    prediction has an identity transform, zero ``std`` and no tube. See the module for an
    example.
    """

    uses_oracle_goal = True

    def __init__(self, dt: float = 0.05, n_weights_per_dim: int = 30, alpha_y: float = 25.0,
                 beta_y: float = 6.25, phase: str = "time", velocity_window: int = 3):
        if phase not in ("time", "arclength"):
            raise ValueError(f"phase must be 'time' or 'arclength', got {phase!r}")
        if dt <= 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.dt = float(dt)
        self.n_weights_per_dim = int(n_weights_per_dim)
        self.alpha_y = float(alpha_y)
        self.beta_y = float(beta_y)
        self.phase = phase
        self.velocity_window = int(velocity_window)
        self.demo_: np.ndarray | None = None
        self._dmp = None

    def fit(self, demo) -> DMPPeer:
        from movement_primitives.dmp import DMP

        demo = as_trajectory(demo, "demo", min_len=3)
        n = len(demo)
        self._dmp = DMP(n_dims=demo.shape[1], execution_time=(n - 1) * self.dt, dt=self.dt,
                        n_weights_per_dim=self.n_weights_per_dim, alpha_y=self.alpha_y,
                        beta_y=self.beta_y)
        self._dmp.imitate(np.arange(n) * self.dt, demo)
        self.demo_ = demo
        return self

    def _start_index(self, prompt: np.ndarray, goal: np.ndarray) -> int:
        k = len(prompt)
        if self.phase == "time":
            return k - 1
        demo = self.demo_
        span_demo = np.linalg.norm(demo[-1] - demo[0])
        span_prompt = np.linalg.norm(goal - prompt[0])
        scale = span_prompt / span_demo if span_demo > 0 and span_prompt > 0 else 1.0
        s_demo = arc_length(demo)
        s_prompt = np.linalg.norm(np.diff(prompt, axis=0), axis=1).sum() / scale
        return int(min(np.searchsorted(s_demo, s_prompt), len(demo) - 2))

    def predict(self, prompt, max_steps: int | None = None, stop: bool = True,
                goal=None) -> Prediction:
        """Continue ``prompt`` (k, d) towards ``goal`` (d,). ``stop`` is accepted and ignored."""
        if self._dmp is None:
            raise ValueError("DMPPeer is not fitted; call fit(demo) first")
        if goal is None:
            raise ValueError("DMPPeer needs goal= (the oracle end point of the target)")
        d = self.demo_.shape[1]
        prompt = as_trajectory(prompt, "prompt", dim=d)
        goal = np.asarray(goal, dtype=float).reshape(d)
        n_demo = len(self.demo_)
        i0 = self._start_index(prompt, goal)
        steps = max(n_demo - 1 - i0, 1)
        if max_steps is not None:
            steps = max(min(steps, int(max_steps)), 1)
        w = max(1, min(self.velocity_window, len(prompt) - 1))
        velocity = (prompt[-1] - prompt[-1 - w]) / (w * self.dt)

        dmp = self._dmp
        dmp.configure(start_y=prompt[0], goal_y=goal)
        dmp.reset()
        dmp.t = i0 * self.dt
        dmp.current_y = prompt[-1].copy()
        dmp.current_yd = velocity.copy()
        dmp.initialized = True
        y, yd = dmp.current_y.copy(), dmp.current_yd.copy()
        out = np.empty((steps, d))
        for h in range(steps):
            y, yd = dmp.step(y, yd)
            out[h] = y
        return Prediction(out, np.zeros((steps, d)), "max_steps", Similarity.identity(d),
                          {"method": "dmp", "oracle_goal": True, "start_index": i0,
                           "phase": self.phase})
