"""Multi-demonstration peers: what a few-shot model is compared with.

A skill is given as K *renditions* -- K demonstrations of one skill, each a (T_k, d) array
(d = 2 or 3, the same d for all; any lengths, placements, scales and rotations).
``fit(renditions)`` takes a list of them, or one array (K = 1).

* :class:`MultiReferenceReplay` -- aligns the prompt with every rendition (the alignment of
  the replay peer, conf/model/procrustes_replay.yaml), picks the rendition with the lowest
  alignment score and replays it from the matched point: one
  :class:`~p2a.baselines.ProcrustesReplay` per rendition. With K = 1 it *is* the replay peer.
* :class:`ProMPPeer` -- a probabilistic movement primitive (movement_primitives' ``ProMP``)
  over the renditions mapped into rendition 0's frame and parametrised by arc-length phase,
  conditioned on the prompt.

:func:`peer_rows` measures both on LASA's single-shape sets (renditions from demos 0..K-1,
prompts from other people's demos, moved by the benchmark's random similarities);
:func:`peer_table` summarises the rows (median / p90 shape error).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from p2a.baselines import ProcrustesReplay
from p2a.geometry import ProcrustesAlignment, arc_length, arc_length_resample
from p2a.prediction import Prediction
from p2a.validation import as_trajectory, positive, positive_int, require_moving

#: The replay peer's alignment settings, as conf/model/procrustes_replay.yaml configures it
#: (tests/bench/test_peers.py checks the two agree).
REPLAY_SETTINGS = dict(points=64, pace_range=1.5, pace_weight=0.3, tempo_range=4.0,
                       tempo_factor=2.0, coarse_points=32)


def as_renditions(renditions, min_len: int = 3) -> list[np.ndarray]:
    """K renditions as a list of float (T_k, d) arrays of one d, or ``ValueError`` naming the
    rendition at fault. One (T, d) array (or a (K, T, d) array) is accepted too.

    >>> [r.shape for r in as_renditions(np.zeros((1, 5, 2)) + np.arange(5)[:, None])]
    [(5, 2)]
    >>> as_renditions([np.eye(3)[:, :2], np.eye(3)])
    Traceback (most recent call last):
    ...
    ValueError: rendition 1 must have shape (T, 2), got (3, 3)
    """
    if hasattr(renditions, "detach"):  # torch.Tensor
        renditions = renditions.detach().cpu().numpy()
    if isinstance(renditions, np.ndarray):
        if renditions.ndim == 2:
            renditions = [renditions]
        elif renditions.ndim == 3:
            renditions = list(renditions)
        else:
            raise ValueError(f"renditions must be a list of (T, d) arrays, a (T, d) array or a "
                             f"(K, T, d) array, got shape {renditions.shape}")
    else:
        renditions = list(renditions)
        if renditions and all(np.ndim(r) == 1 for r in renditions):  # one list of points
            renditions = [renditions]
    if not renditions:
        raise ValueError("no renditions given")
    out, dim = [], None
    for i, r in enumerate(renditions):
        r = as_trajectory(r, f"rendition {i}", min_len=min_len, dim=dim)
        require_moving(r, f"rendition {i}")
        dim = r.shape[1]
        out.append(r)
    return out


def _with_info(pred: Prediction, **info) -> Prediction:
    return dataclasses.replace(pred, info={**pred.info, **info})


class MultiReferenceReplay:
    """Replay the best-matching of K renditions (lowest alignment score) from its matched point.

    ``predict(prompt (k, d))`` returns the chosen rendition's
    :class:`~p2a.baselines.ProcrustesReplay` prediction: positions (H, d) in the prompt's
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
            return _with_info(first.predict(prompt, max_steps, stop), rendition=0)
        scores = [float(r.alignment.align(r.demo, prompt).score) for r in self.replays]
        best = int(np.argmin(scores))
        return _with_info(self.replays[best].predict(prompt, max_steps, stop), rendition=best,
                          scores=scores)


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


PEERS = {"multi_replay": MultiReferenceReplay, "promp": ProMPPeer}
"""The peers :func:`peer_rows` measures, by name."""


def single_shapes() -> dict[str, list[str]]:
    """LASA's 26 single-shape sets (no ``Multi_Models_*``), by the benchmark's dev/test halves
    (:func:`p2a.bench.lasa.split_halves`, 13 each)."""
    from p2a.bench import lasa

    return {half: [n for n in names if not n.startswith(lasa.MIXED_PREFIX)]
            for half, names in lasa.split_halves().items()}


def peer_rows(shapes=("dev", "test"), ks=(1, 2, 3), fractions=(0.3, 0.5),
              prompts=(3, 4, 5, 6), seed: int = 0, peers=None) -> list[dict]:
    """One row per (peer, K, case): the peers fitted on demos 0..K-1 of each shape, asked to
    complete prompts from demos ``prompts`` moved by the benchmark's random similarity (scale
    0.5-2, rotation, shift; :func:`p2a.bench.cases.make_cases` with reference 0, clean) and
    cut at each of ``fractions`` of their arc length (:func:`p2a.bench.cases.cut_index`).

    ``shapes``: halves or names (:func:`p2a.bench.lasa.resolve_shapes`), ``Multi_Models_*``
    dropped. ``peers``: name -> factory (default :data:`PEERS`). Row keys: peer, K, shape,
    half, demo, fraction, case_id, shape_error, steps, error (empty, or what the case raised;
    its shape error is then NaN).
    """
    import time

    from p2a.bench import lasa
    from p2a.bench.cases import make_cases
    from p2a.bench.runner import score

    peers = PEERS if peers is None else peers
    names = [n for n in lasa.resolve_shapes(shapes if isinstance(shapes, str) else list(shapes))
             if not n.startswith(lasa.MIXED_PREFIX)]
    rows = []
    for name in names:
        demos = lasa.load_shape(name)
        cases = [c for c in make_cases([name], fractions=fractions, jitter=(0.0,), seed=seed,
                                       references=(0,)) if c.demo in set(prompts)]
        for peer, make in peers.items():
            for K in ks:
                model = make().fit(demos[:K])
                for c in cases:
                    row = {"peer": peer, "K": int(K), "shape": name, "half": c.half,
                           "demo": c.demo, "fraction": c.fraction, "case_id": c.case_id,
                           "shape_error": float("nan"), "steps": 0, "error": ""}
                    t0 = time.perf_counter()
                    try:
                        pred = model.predict(c.prompt)
                        got = score(c.truth, pred.positions, last=c.prompt[-1])
                        row.update(shape_error=got["shape_error"], steps=got["steps"])
                    except ValueError as exc:
                        row["error"] = f"{type(exc).__name__}: {exc}"
                    row["time_s"] = time.perf_counter() - t0
                    rows.append(row)
    return rows


def peer_table(rows: list[dict]) -> list[dict]:
    """Median and p90 shape error (finite values) per (peer, K, half, fraction), sorted.

    >>> peer_table([{"peer": "promp", "K": 1, "half": "dev", "fraction": 0.5,
    ...              "shape_error": e} for e in (0.1, 0.2, 0.3)])
    [{'peer': 'promp', 'K': 1, 'half': 'dev', 'fraction': 0.5, 'n': 3, 'median': 0.2, 'p90': 0.28}]
    """
    groups: dict[tuple, list[float]] = {}
    for r in rows:
        groups.setdefault((r["peer"], r["K"], r["half"], r["fraction"]), []).append(
            r["shape_error"])
    out = []
    for (peer, K, half, f), errs in sorted(groups.items()):
        a = np.asarray(errs, dtype=float)
        a = a[np.isfinite(a)]
        out.append({"peer": peer, "K": K, "half": half, "fraction": f, "n": int(len(a)),
                    "median": round(float(np.median(a)), 6) if len(a) else float("nan"),
                    "p90": round(float(np.percentile(a, 90)), 6) if len(a) else float("nan")})
    return out
