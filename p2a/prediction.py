"""The result type every predictor in p2a returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from p2a.geometry import Similarity

STOP_REASONS = ("converged", "max_steps")


@dataclass
class Prediction:
    """A predicted continuation of a prompt.

    ``positions`` (H, 2): the continuation after the prompt's last sample, in the prompt's
    frame. ``std`` (H, d): per-step posterior std of the model's outputs (d = 3 feature
    increments for GeoGP, 2 coordinates for CartesianGP, zeros for replay). ``position_std``
    (H,): an approximate positional 1σ in the prompt's units, for plotting bands.
    ``stop_reason``: ``"converged"`` (the stopping rule fired, or a replay ran out) or
    ``"max_steps"``. ``transform``: the similarity found, demo frame -> prompt frame.
    ``info``: strategy details (alignment, checkpoints, matched length, thresholds).

    >>> p = Prediction(np.zeros((3, 2)), np.zeros((3, 3)), "max_steps", Similarity())
    >>> p.steps
    3
    """

    positions: np.ndarray
    std: np.ndarray
    stop_reason: str
    transform: Similarity
    position_std: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.position_std is None:
            self.position_std = np.zeros(len(self.positions))

    @property
    def steps(self) -> int:
        """Number of predicted samples H."""
        return len(self.positions)

    @property
    def stop_point(self) -> np.ndarray:
        """The last predicted position (2,); raises if nothing was predicted."""
        if not len(self.positions):
            raise ValueError("empty prediction has no stop point")
        return self.positions[-1]
