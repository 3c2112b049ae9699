"""Replay from whichever of K renditions aligns best: :class:`MultiReferenceReplay`.
"""

from __future__ import annotations

import numpy as np

from p2a.prediction import Prediction
from p2a.predictors.base import REPLAY_SETTINGS, as_renditions, with_info
from p2a.predictors.replay import ProcrustesReplay
from p2a.validation import as_trajectory, require_moving


class MultiReferenceReplay:
    """Replay the best-matching of K renditions (lowest alignment score) from its matched point.

    ``predict(prompt (k, d))`` returns the chosen rendition's
    :class:`~p2a.predictors.replay.ProcrustesReplay` prediction: positions (H, d) in the prompt's
    frame, zero ``std`` (H, d), the replay's tube; ``info["rendition"]`` is the chosen index,
    ``info["scores"]`` every rendition's score. Keyword arguments go to each ProcrustesReplay
    (default: :data:`REPLAY_SETTINGS`, the replay peer's configuration).

    >>> t = np.linspace(0, np.pi, 80)
    >>> arc = np.c_[np.cos(t), np.sin(t)]
    >>> line = np.c_[np.linspace(0, 2, 80), np.zeros(80)]
    >>> pred = MultiReferenceReplay().fit([line, arc]).predict(3 * arc[:40] + 1)
    >>> pred.info["rendition"], pred.positions.shape, bool(np.allclose(pred.positions, 3 * arc[40:] + 1))
    (1, (40, 2), True)
    """

    def __init__(self, **replay):
        self.replay_settings = {**REPLAY_SETTINGS, **replay}
        ProcrustesReplay(**self.replay_settings)  # validate now
        self.replays: list[ProcrustesReplay] = []

    def fit(self, renditions) -> MultiReferenceReplay:
        self.replays = [ProcrustesReplay(**self.replay_settings).fit(r)
                        for r in as_renditions(renditions)]
        return self

    def predict(self, prompt, max_steps: int | None = None, stop: bool = True) -> Prediction:
        if not self.replays:
            raise ValueError("MultiReferenceReplay is not fitted: call fit(renditions) first")
        d = self.replays[0].demo.shape[1]
        first = self.replays[0]
        prompt = as_trajectory(prompt, "prompt", min_len=first.min_prompt, dim=d)
        require_moving(prompt, "prompt")
        if len(self.replays) == 1:
            return with_info(first.predict(prompt, max_steps, stop), rendition=0)
        scores = [float(r.alignment.align(r.demo, prompt).score) for r in self.replays]
        best = int(np.argmin(scores))
        return with_info(self.replays[best].predict(prompt, max_steps, stop), rendition=best,
                          scores=scores)
