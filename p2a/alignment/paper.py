"""The paper's alignment: rotation from start headings, scale from checkpoints.
"""

from __future__ import annotations

import numpy as np

from p2a.alignment.base import Alignment, AlignmentStrategy
from p2a.geometry.paths import path_length, polar_features, start_heading, wrap_angle
from p2a.geometry.similarity import Similarity, rotation
from p2a.validation import positive, positive_int


class PaperAlignment(AlignmentStrategy):
    """The paper's alignment: rotation from the start headings, scale λ from checkpoints.

    Checkpoints are ``checkpoints`` demo samples evenly spaced in time. Checkpoint i (demo
    sample ǩ_i, angle θ̌_i about the demo's start, radius ř_i) counts as reached once the prompt
    has ǩ_i samples (the paper's C(t_k)); its prompt partner is the sample within
    ±``tolerance``·ǩ_i of ǩ_i whose angle (about the prompt's start, from its own heading) is
    closest to θ̌_i — the paper's use of the angle's invariance under scaling. λ is the mean of
    r/ř over the reached checkpoints whose ř is at least 5 % of the demo's largest radius.

    Fallback before the first checkpoint (or if none is usable): λ is the ratio of the prompt's
    radius at its last sample to the demo's radius at the same sample index, a one-point
    checkpoint at "now".

    >>> demo = np.c_[np.linspace(0, 1, 50), np.sin(np.linspace(0, 3, 50))]
    >>> a = PaperAlignment().align(demo, 2 * demo[:30] + 1)
    >>> round(a.transform.scale, 6)
    2.0
    """

    name = "paper"

    def __init__(self, heading_samples: int = 3, checkpoints: int = 10, tolerance: float = 0.25):
        self.heading_samples = positive_int(heading_samples, "heading_samples")
        self.checkpoints = positive_int(checkpoints, "checkpoints")
        self.tolerance = positive(tolerance, "checkpoint tolerance")

    def checkpoint_indices(self, n_demo: int) -> np.ndarray:
        idx = np.round(np.arange(1, self.checkpoints + 1) * (n_demo - 1) / self.checkpoints)
        return np.unique(idx.astype(int))

    def align(self, demo: np.ndarray, prompt: np.ndarray) -> Alignment:
        if demo.shape[1] != 2:
            raise ValueError("the paper's alignment is planar (heading angles); "
                             "use alignment 'procrustes' for 3-D skills")
        hd = start_heading(demo, self.heading_samples)
        hp = start_heading(prompt, self.heading_samples)
        rd, thd = polar_features(demo, demo[0], hd)
        rp, thp = polar_features(prompt, prompt[0], hp)
        k = len(prompt)
        ratios, used = [], []
        for ci in self.checkpoint_indices(len(demo)):
            if ci > k - 1 or rd[ci] < 0.05 * rd.max():
                continue
            lo = max(1, int(np.floor(ci * (1 - self.tolerance))))
            hi = min(k - 1, int(np.ceil(ci * (1 + self.tolerance))))
            j = lo + int(np.argmin(np.abs(wrap_angle(thp[lo:hi + 1] - thd[ci]))))
            ratios.append(rp[j] / rd[ci])
            used.append((int(ci), j))
        if ratios:
            lam = float(np.mean(ratios))
            fallback = False
        else:
            j = min(k, len(demo)) - 1
            if rd[j] <= 0 or rp[j] <= 0:
                raise ValueError("prompt too short to estimate the scale: it has not left its start")
            lam = float(rp[j] / rd[j])
            fallback = True
        angle = hp - hd
        t = prompt[0] - lam * rotation(angle) @ demo[0]
        T = Similarity(lam, angle, t)
        n = min(k, len(demo))
        misfit = np.linalg.norm(prompt[:n] - T.apply(demo[:n]), axis=1).mean()
        residual = float(misfit / max(path_length(prompt), 1e-300))
        return Alignment(T, residual, n, {
            "alignment": self.name, "checkpoints": used, "fallback": fallback,
            "heading_demo": hd, "heading_prompt": hp, "scale": lam})


__all__ = ["PaperAlignment"]
