"""The result type every predictor in p2a returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from p2a.geometry.similarity import Similarity
from p2a.uncertainty import TubeCalibration, TubeInputs

STOP_REASONS = ("converged", "max_steps")
ONE_SIGMA = 0.6827


@dataclass
class Prediction:
    """A predicted continuation of a prompt.

    ``positions`` (H, 2): the continuation after the prompt's last sample, in the prompt's
    frame. ``std`` (H, m): per-step posterior std of the model's own outputs (m = 3 feature
    increments for GeoGP, 2 coordinates for CartesianGP, zeros for replay) — model internals,
    not a positional uncertainty: use :meth:`tube`. ``stop_reason``: ``"converged"`` (the
    stopping rule fired, or a replay ran out), ``"phase_end"`` (GeoGP: the rollout never came
    near the demonstration's end point as mapped into the prompt's frame, and was cut back to
    where its own phase reached the demonstration's end) or ``"max_steps"``. ``transform``: the
    similarity found, demo frame -> prompt frame. ``info``: strategy details (alignment,
    checkpoints, matched length, thresholds). ``tube_inputs`` and ``calibration`` make the
    tube (:mod:`p2a.uncertainty`).

    Whether the prompt fits the skill at all is :attr:`fits`, with its number :attr:`misfit`:
    a prompt that does not (another shape, a mirrored drawing) is still predicted — the
    model's best continuation, its ``stop_reason`` as the rollout ended — but ``fits`` is
    False and ``info["misfit_note"]`` says why in one line. The stop reason says how the
    rollout ended, not whether the prompt fits, so it is left as it is (a consumer that reads
    only ``stop_reason``, such as the combination of renditions or a takeover report, keeps
    working, and one that cares reads ``fits``).

    A prediction of a drawing of several strokes (:class:`~p2a.drawing.Drawing`) is in
    :attr:`strokes`: the rest of the prompt's last stroke first (empty where the prompt
    ended at a lift), then each remaining stroke; ``positions`` holds them one after the
    other (``stroke_sizes`` says where each ends) and the pen is up between them.

    >>> p = Prediction(np.zeros((3, 2)), np.zeros((3, 3)), "max_steps", Similarity())
    >>> p.steps, p.fits, len(p.strokes)
    (3, True, 1)
    >>> q = Prediction(np.zeros((5, 2)), np.zeros((5, 3)), "converged", Similarity(),
    ...                stroke_sizes=(0, 3, 2))
    >>> [len(s) for s in q.strokes], [len(s) for s in q.truncated(4).strokes]
    ([0, 3, 2], [0, 3, 1])
    """

    positions: np.ndarray
    std: np.ndarray
    stop_reason: str
    transform: Similarity
    info: dict = field(default_factory=dict)
    tube_inputs: TubeInputs | None = None
    calibration: TubeCalibration | None = None
    stroke_sizes: tuple[int, ...] | None = None

    def __post_init__(self):
        if self.stroke_sizes is not None:
            sizes = tuple(int(n) for n in self.stroke_sizes)
            if any(n < 0 for n in sizes) or sum(sizes) != len(self.positions):
                raise ValueError(f"stroke_sizes {sizes} do not add up to the {len(self.positions)} "
                                 "predicted samples")
            self.stroke_sizes = sizes

    @property
    def strokes(self) -> tuple[np.ndarray, ...]:
        """The predicted strokes, each (H_i, d), in drawing order; a one-stroke prediction's
        is ``(positions,)``."""
        if self.stroke_sizes is None:
            return (self.positions,)
        cuts = np.cumsum(self.stroke_sizes)[:-1]
        return tuple(np.split(self.positions, cuts))

    @property
    def steps(self) -> int:
        """Number of predicted samples H."""
        return len(self.positions)

    @property
    def misfit(self) -> float:
        """How badly the prompt fits the skill: the alignment's scale-free residual, the mean
        distance of corresponding prompt and demonstration points over the prompt's path
        length (``info["residual"]``): 0 for an exact moved prefix, at most 0.043 for a prompt
        from another demonstration of a LASA shape (median 0.008), typically 0.05–0.2 for a
        mirrored prompt or another shape — though one whose start is nearly straight fits
        its mirror image about as well. With several renditions, the best rendition's (the
        one the combination follows). NaN where the predictor reports none."""
        value = self.info.get("residual")
        return float("nan") if value is None else float(value)

    @property
    def fits(self) -> bool:
        """Whether the prompt fits the skill (``info["fits"]``): for GeoGP, :attr:`misfit` ≤
        its ``misfit_threshold``, and not a prompt whose mirror image fits far better
        (``mirror_check``; :meth:`p2a.GeoGP.fit_verdict`); where it is False,
        ``info["misfit_note"]`` says why. True for a predictor that judges no fit (the peers:
        replay, CartesianGP, DMP, ProMP) and for ``misfit_threshold`` and ``mirror_check``
        both None (the ``paper`` preset)."""
        return bool(self.info.get("fits", True))

    @property
    def stop_point(self) -> np.ndarray:
        """The last predicted position (2,); raises if nothing was predicted."""
        if not len(self.positions):
            raise ValueError("empty prediction has no stop point")
        return self.positions[-1]

    def tube(self, level: float = 0.95) -> np.ndarray:
        """Calibrated half-widths (H,) in the prompt's units: the true continuation of a
        prompt taken from another demonstration of the shape lies within them at the nominal
        ``level``, read both ways — each predicted sample within its half-width of the true
        path, and each true sample within the half-width of some predicted sample (measured on
        held-out demonstrations; docs/results.md, *Uncertainty*)."""
        if self.tube_inputs is None or self.calibration is None:
            raise ValueError("this prediction carries no calibrated tube")
        return self.calibration.half_width(self.tube_inputs, level)

    @property
    def position_std(self) -> np.ndarray:
        """The tube at one-sigma coverage (H,), prompt units (for plotting bands)."""
        return self.tube(ONE_SIGMA)

    def truncated(self, n: int, reason: str = "max_steps") -> Prediction:
        """The first ``n`` samples, with ``reason`` as the stop reason if any were cut."""
        if n >= self.steps:
            return self
        inputs = None if self.tube_inputs is None else self.tube_inputs.sliced(n)
        sizes = None
        if self.stroke_sizes is not None:   # the strokes up to sample n, the last one cut
            ends = np.cumsum(self.stroke_sizes)
            keep = int(np.searchsorted(ends, n, side="left")) + 1
            sizes = (*self.stroke_sizes[:keep - 1], n - (int(ends[keep - 2]) if keep > 1 else 0))
        return Prediction(self.positions[:n], self.std[:n], reason, self.transform,
                          self.info, inputs, self.calibration, sizes)
