"""A probabilistic movement primitive over K renditions: :class:`ProMPPeer`.
"""

from __future__ import annotations

import numpy as np

from p2a.alignment.procrustes import ProcrustesAlignment
from p2a.geometry.paths import arc_length, arc_length_resample
from p2a.prediction import Prediction
from p2a.predictors.base import REPLAY_SETTINGS, as_renditions
from p2a.validation import as_trajectory, positive, positive_int, require_moving


class ProMPPeer:
    """A ProMP over K renditions in arc-length phase, conditioned on the prompt.

    Fit: each rendition is mapped into rendition 0's frame by the similarity the Procrustes
    alignment (:data:`REPLAY_SETTINGS`) finds between rendition 0 and the whole rendition
    (resampled to rendition 0's sample count first, so the tempo prior is neutral), resampled
    to ``n_samples`` points by arc length (phase = arc-length fraction in [0, 1]); each
    rendition's weights come from ProMP's ridge regression (``ProMP.weights``), their mean and
    covariance (unbiased, K >= 2) make the weight distribution, plus an isotropic prior
    ``(prior_std * size)^2 I`` (size = rendition 0's largest extent). K renditions span only
    K - 1 directions of the 2 x ``n_weights_per_dim`` weight space, and K = 1 none: the prior
    is what lets the conditioned mean bend through a prompt that no rendition explains, and
    with K = 1 it is the whole covariance (the ProMP then carries no learnt variability).

    ``n_weights_per_dim`` = 25: fitted to a LASA rendition (100 samples by arc length), 25 RBFs
    miss it by at most 0.5 % of its extent in the median, 1.7 % at worst (15: 1.0 / 3.2 %; 40:
    0.34 / 1.3 %, little more for 60 % more weights), and the dev half's shape error is flat
    across 20-30 (median 0.054-0.057 with K = 3): enough for the shapes' corners, few enough
    that 20 conditioning points pin the weights near the prompt.

    Predict (prompt (k, d)): the prompt is aligned with rendition 0 (similarity T, rendition 0
    -> prompt frame, and the matched segment); the prompt ends at phase φ = arc-length fraction
    of rendition 0 at the matched end. The prompt, resampled to ``condition_points`` points by
    arc length and mapped into rendition 0's frame by T⁻¹, conditions the ProMP
    (``condition_position``, observation std ``obs_std * size``) at phases spread evenly over
    the matched segment. The conditioned mean at H phases evenly in (φ, 1], mapped by T, is the
    prediction; H = mean rendition length × (1 - φ) × (k / matched length), the prompt's pace.
    ``std`` (H, d): the conditioned ProMP's per-coordinate std, in the prompt's frame. No
    calibrated tube. ``stop`` is accepted and ignored (the mean runs to phase 1).

    >>> t = np.linspace(0, np.pi, 80)
    >>> arcs = [np.c_[np.cos(t), (1 + 0.1 * j) * np.sin(t)] for j in range(3)]
    >>> pred = ProMPPeer().fit(arcs).predict(2 * arcs[0][:40] + 1)
    >>> pred.positions.shape, pred.std.shape, round(pred.info["phase_end"], 3)
    ((41, 2), (41, 2), 0.494)
    >>> bool(np.abs(pred.positions[-1] - (2 * arcs[0][-1] + 1)).max() < 0.05)
    True
    """

    def __init__(self, n_weights_per_dim: int = 25, n_samples: int = 100,
                 prior_std: float = 0.05, obs_std: float = 0.005, condition_points: int = 20,
                 ridge: float = 1e-8, **alignment):
        self.n_weights_per_dim = positive_int(n_weights_per_dim, "n_weights_per_dim", minimum=2)
        self.n_samples = positive_int(n_samples, "n_samples", minimum=3)
        self.prior_std = positive(prior_std, "prior_std")
        self.obs_std = positive(obs_std, "obs_std")
        self.condition_points = positive_int(condition_points, "condition_points", minimum=2)
        self.ridge = positive(ridge, "ridge")
        self.alignment = ProcrustesAlignment(**{**REPLAY_SETTINGS, **alignment})
        self.promp_ = None

    def fit(self, renditions) -> ProMPPeer:
        from movement_primitives.promp import ProMP

        rends = as_renditions(renditions)
        r0 = rends[0]
        d = r0.shape[1]
        mapped = [r0]
        for r in rends[1:]:
            found = self.alignment.align(r0, arc_length_resample(r, len(r0)))
            mapped.append(found.transform.inverse().apply(r))
        phase = np.linspace(0.0, 1.0, self.n_samples)
        promp = ProMP(n_dims=d, n_weights_per_dim=self.n_weights_per_dim)
        W = np.stack([promp.weights(phase.copy(), arc_length_resample(m, self.n_samples),
                                    lmbda=self.ridge) for m in mapped])
        self.size_ = float(np.ptp(r0, axis=0).max())
        cov = np.cov(W, rowvar=False) if len(W) > 1 else np.zeros((W.shape[1],) * 2)
        cov = cov + (self.prior_std * self.size_) ** 2 * np.eye(W.shape[1])
        promp.from_weight_distribution(W.mean(axis=0), cov)
        self.promp_, self.renditions_ = promp, rends
        self.arc0_ = arc_length(r0)
        self.mean_length_ = float(np.mean([len(r) for r in rends]))
        return self

    def predict(self, prompt, max_steps: int | None = None, stop: bool = True) -> Prediction:
        if self.promp_ is None:
            raise ValueError("ProMPPeer is not fitted: call fit(renditions) first")
        r0 = self.renditions_[0]
        d = r0.shape[1]
        prompt = as_trajectory(prompt, "prompt", min_len=3, dim=d)
        require_moving(prompt, "prompt")
        found = self.alignment.align(r0, prompt)
        T = found.transform
        s0 = self.arc0_
        phi0 = float(s0[found.matched_start] / s0[-1])
        phi1 = float(s0[found.matched_end - 1] / s0[-1])
        m = self.condition_points
        local = T.inverse().apply(arc_length_resample(prompt, m))
        obs = (self.obs_std * self.size_) ** 2 * np.eye(d)
        promp = self.promp_
        for y, t in zip(local, np.linspace(phi0, phi1, m)):
            promp = promp.condition_position(y, y_cov=obs, t=t, t_max=1.0)
        full = max(1, int(round(self.mean_length_ * (1.0 - phi1) * len(prompt)
                                / found.matched_length)))
        phases = phi1 + (1.0 - phi1) * np.arange(1, full + 1) / full
        reason = "converged"
        if max_steps is not None and full > positive_int(max_steps, "max_steps"):
            phases, reason = phases[:int(max_steps)], "max_steps"
        grid = np.concatenate([[0.0], phases, [1.0]])  # ProMP normalises phases by their max
        mean = promp.mean_trajectory(grid.copy())[1:-1]
        cov = promp.cov_trajectory(grid.copy())
        n = len(grid)
        blocks = cov.reshape(d, n, d, n)[:, np.arange(1, n - 1), :, np.arange(1, n - 1)]
        R = T.scale * T.rotation  # (H, d, d) blocks into the prompt's frame
        var = np.einsum("ij,hjk,ik->hi", R, blocks, R)
        positions = T.apply(mean).reshape(-1, d)
        std = np.sqrt(np.clip(var, 0.0, None)).reshape(-1, d)
        return Prediction(positions, std, reason, T, {
            "method": "promp", "alignment": self.alignment.name, "renditions": len(self.renditions_),
            "phase_start": phi0,
            "phase_end": phi1, "matched_length": found.matched_length,
            "matched_start": found.matched_start, "residual": found.residual,
            "n_weights_per_dim": self.n_weights_per_dim})
