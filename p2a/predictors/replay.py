"""Align the best-matching demo prefix to the prompt and replay the rest: :class:`ProcrustesReplay`.
"""

from __future__ import annotations

import numpy as np

from p2a.alignment.procrustes import ProcrustesAlignment
from p2a.config import plain
from p2a.prediction import Prediction
from p2a.uncertainty import TubeInputs, load_calibration
from p2a.validation import as_trajectory, positive_int, require_moving


class ProcrustesReplay:
    """Replay the demo's remainder through the similarity of its best-matching prefix.

    >>> from p2a.datasets.demos import load_demo
    >>> demo = load_demo("s")
    >>> pred = ProcrustesReplay().fit(demo).predict(2 * demo[:80])
    >>> pred.steps == len(demo) - 80, bool(np.allclose(pred.positions, 2 * demo[80:]))
    (True, True)
    """

    def __init__(self, points: int = 64, min_prompt: int = 3, pace_range: float | None = None,
                 pace_weight: float = 0.0, calibration="procrustes_replay", segments: bool = False,
                 start_weight: float = 0.0, start_penalty: float = 0.0,
                 coarse_points: int | None = None, tempo_range: float | None = None,
                 tempo_factor: float = 2.0, relative_pace: float | None = None):
        self.calibration = load_calibration(plain(calibration))
        self.alignment = ProcrustesAlignment(points=points, pace_range=pace_range,
                                             pace_weight=pace_weight, segments=segments,
                                             start_weight=start_weight,
                                             start_penalty=start_penalty,
                                             coarse_points=coarse_points,
                                             tempo_range=tempo_range, tempo_factor=tempo_factor,
                                             relative_pace=relative_pace)
        self.min_prompt = positive_int(min_prompt, "min_prompt", minimum=2)
        self.demo = None

    def fit(self, demo) -> ProcrustesReplay:
        demo = as_trajectory(demo, "demonstration", min_len=3)
        require_moving(demo, "demonstration")
        self.demo = demo
        return self

    def predict(self, prompt, max_steps: int | None = None, stop: bool = True) -> Prediction:
        if self.demo is None:
            raise ValueError("ProcrustesReplay is not fitted: call fit(demo) first")
        d = self.demo.shape[1]
        prompt = as_trajectory(prompt, "prompt", min_len=self.min_prompt, dim=d)
        require_moving(prompt, "prompt")
        found = self.alignment.align(self.demo, prompt)
        rest = found.transform.apply(self.demo[found.matched_end:])
        reason = "converged"
        if max_steps is not None:
            max_steps = positive_int(max_steps, "max_steps")
            if len(rest) > max_steps:
                rest, reason = rest[:max_steps], "max_steps"
        info = dict(found.info, residual=found.residual)
        rest = rest.reshape(-1, d)
        return Prediction(rest, np.zeros((len(rest), d)), reason, found.transform, info,
                          TubeInputs.build(prompt, rest, found.residual, np.zeros(len(rest))),
                          self.calibration)
