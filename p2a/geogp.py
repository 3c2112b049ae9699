"""GeoGP: geometry-invariant one-shot GP prediction (the paper's §III, DESIGN.md §2).

The same code serves planar (T, 2) and spatial (T, 3) skills. fit: the demonstration's
direction features about its first sample (directions in its start frame — in the plane,
angles from its start heading —, radii over its largest radius; :mod:`p2a.features`) ->
sliding windows -> 1 + d GPs on the per-step feature increments. predict: an alignment
strategy finds the similarity T mapping the demo frame onto the prompt; the prompt, mapped
back by T⁻¹, is encoded in the demo's feature frame; the GPs roll the features forward
(windows slide over predicted features once the prompt is used up; :mod:`p2a.rollout`); each
predicted feature is decoded exactly (p = p0 + F r̄ u, F the start frame, u the unit
direction; in the plane u = [cos θ̄, sin θ̄]) and mapped by T into the prompt's frame. Because
every quantity the rollout sees is invariant, predict(s·R·prompt + t) = s·R·predict(prompt) + t
for any rotation R of the plane or of space.
"""

from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

# imported with the module, not at the first noisy prompt: the first import takes ~0.5 s,
# which a takeover would otherwise pay in its latency
from scipy.signal import savgol_filter

from p2a import checkpoint
from p2a.config import plain
from p2a.features import FEATURE_KINDS, FeatureFrame, FeatureLayout, dataset
from p2a.geometry import Similarity, arc_length, direction_features, make_alignment, start_frame
from p2a.gp import GPModelSet, TrainSettings, parse_local_experts
from p2a.prediction import Prediction
from p2a.rollout import (
    EndTest,
    FeatureStep,
    PositionDecoder,
    ReplayGuard,
    approach_end,
    end_phase,
    position_variance,
)
from p2a.uncertainty import TubeInputs, load_calibration
from p2a.validation import as_trajectory, positive, positive_int, require_moving

#: The one preset table: every GeoGP setting of each named preset. ``default`` is the
#: project's best settings (what ``GeoGP()`` builds; chosen on the development halves of the
#: LASA benchmark and of the shape corpus, see docs/benchmark.md); ``paper`` is the paper's
#: §IV-A exactly, for reproduction. :class:`GeoGPConfig`'s field defaults are read from the
#: ``default`` row, so no default is written twice.
PRESETS: dict[str, dict] = {
    "default": {
        "window": 10,
        "features": "xi",                 # "xi" (3w inputs) | "xi+dxi" (6w inputs)
        "kernel": "rbf",                  # name, {"name": ...} or a {"_target_": ...} node
        "ard": False,                     # one lengthscale per output (True: per input dim)
        "lengthscale": 1.0,               # the start value when train has no prior
        "outputscale": 1.0,
        "noise": 0.01,                    # σn², the start value when trained
        # hyperparameters from the demo: MAP under a lengthscale prior (p2a.gp.TrainSettings)
        "train": True,
        "standardise_targets": True,      # the GP sees increments scaled to unit variance
        # Procrustes with a tempo prior for time-sampled prompts (20 Hz streams): prefixes
        # within 1.5× of the prompt's samples, 0.3·log²(L/k) added to the misfit; one drawn
        # up to 4× faster or slower must fit twice as well (docs/results.md, "Prompts drawn at
        # another pace"). A 32-point coarse pass, and in a library the 8 best skills refined.
        "alignment": {"name": "procrustes", "pace_range": 1.5, "pace_weight": 0.3,
                      "tempo_range": 4.0, "tempo_factor": 2.0, "coarse_points": 32,
                      "refine_top": 8},
        "heading_samples": 3,             # samples in the start-heading chord
        "renormalise": True,              # put predicted (cos, sin) back on the unit circle
        "retime": True,                   # roll out at the demo's pace, return at the prompt's
        "stop_tolerance": 0.05,           # δ_d as a fraction of the demo's largest radius
        "stop_at_closest": True,          # inside δ_d, stop at the closest approach to the end
        "land_on_end": True,              # then finish straight to the end point (rollout.approach_end)
        # a rollout that ran to the max_steps guard after passing within this × δ_d of the end
        # point (armed, in phase) is cut back to that closest approach (0 or None: never)
        "stop_recover": 2.0,
        "stop_phase": 0.9,                # arm the end test once the rollout's nearest demo
                                          # window is this far through the demo (None: never)
        "stop_past_visits": True,         # and past the demo's own last earlier pass by its
                                          # end point (p2a.rollout.end_phase)
        "max_steps_factor": 1.5,          # max_steps guard = factor × demo length
        # where the GP's doubt (latent / prior variance) passes track_below, the rollout's
        # phase runs on by itself; above ignore_below the step blends into the demo's own,
        # all of it at full_at (p2a.rollout.ReplayGuard; None / False: the GP's step always)
        "extrapolation_guard": {"ignore_below": 0.002, "track_below": 0.02, "full_at": 0.03},
        "min_prompt": None,               # fewest prompt samples accepted (None: window)
        "calibration": "default",         # tube calibration (p2a.uncertainty): name or dict
        # smooth a prompt whose sample noise exceeds threshold × its step (None: never)
        "denoise": {"threshold": 0.1, "window": 9, "order": 3},
        # above this many training windows, local exact GPs along the demo (p2a.experts), each
        # shorter than the gap between a repeated letter's two passes in a long word
        "local_experts": {"above": 1500, "size": 100, "overlap": 25},
        # several renditions: their continuations weighed by a softmax over their alignment
        # scores at this temperature; their tube calibrated on few-shot cases (p2a.renditions)
        "renditions": {"temperature": 0.01, "calibration": "few_shot"},
    },
}
PRESETS["paper"] = {
    **PRESETS["default"],
    "ard": True, "train": False, "standardise_targets": False, "alignment": "paper",
    "renormalise": False, "retime": False, "stop_at_closest": False, "land_on_end": False,
    "stop_recover": None, "stop_phase": None, "stop_past_visits": False, "extrapolation_guard": None,
    "calibration": "paper", "denoise": None, "local_experts": None,
}

# The default with segment alignment, for prompts that may start part-way through a skill:
# the prompt is matched to any demo segment and the rollout continues from its end. Coarse to
# fine — a 16-point pass over every 8th start, the 2 best skills refined — so a 30-skill
# classify + complete took 22 ms (experiments.perf (b), an earlier run; 45–49 ms in a slow
# phase of the machine, against 18–30 ms for the default). Not the default: on the LASA dev
# half it classifies prefix prompts worse (top-1 0.63 against 0.76 at f = 0.5 with the old
# tempo prior: other skills' segments fit too) and continues them a little worse (0.051
# against 0.046).
# Its tempo prior is the default's range of 1.5, without the wider tempo range and ten times
# as heavy: with start and length both free, the segment of a length near the prompt's (in
# samples) is the likelier match. On the dev half's 35 % prompts from 10 / 25 / 40 % that
# took the median shape error from 0.070 / 0.090 / 0.139 to 0.062 / 0.073 / 0.117 (weight
# 0.3 → 3; 1 and 10 did less in the exhaustive search), start-0 prompts unchanged (0.051).
# So a segment prompt must be drawn at about the demo's pace (within 1.5×).
PRESETS["segments"] = {
    **PRESETS["default"],
    "alignment": {"name": "procrustes", "segments": True, "pace_range": 1.5, "pace_weight": 3.0,
                  "coarse_points": 16, "start_stride": 8, "refine_top": 2},
}

_D = PRESETS["default"]


def _default(name):
    value = _D[name]
    if isinstance(value, (dict, list)):
        return field(default_factory=lambda: copy.deepcopy(value))
    return field(default=value)


@dataclass
class GeoGPConfig:
    """Every GeoGP setting; the defaults are :data:`PRESETS` ``["default"]`` (commented
    there). ``GeoGPConfig(**PRESETS["paper"])`` is the paper's §IV-A: w = 10, ξ features
    (3w inputs), ARD RBF with ℓ = 1, σf² = 1, σn² = 0.01 fixed, heading + checkpoint
    alignment, stop on entering δ_d."""

    window: int = _default("window")
    features: str = _default("features")
    kernel: Any = _default("kernel")
    ard: bool = _default("ard")
    lengthscale: float = _default("lengthscale")
    outputscale: float = _default("outputscale")
    noise: float = _default("noise")
    train: Any = _default("train")
    standardise_targets: bool = _default("standardise_targets")
    alignment: Any = _default("alignment")
    heading_samples: int = _default("heading_samples")
    renormalise: bool = _default("renormalise")
    retime: bool = _default("retime")
    stop_tolerance: float = _default("stop_tolerance")
    stop_at_closest: bool = _default("stop_at_closest")
    land_on_end: bool = _default("land_on_end")
    stop_recover: float | None = _default("stop_recover")
    stop_phase: float | None = _default("stop_phase")
    stop_past_visits: bool = _default("stop_past_visits")
    max_steps_factor: float = _default("max_steps_factor")
    extrapolation_guard: Any = _default("extrapolation_guard")
    min_prompt: int | None = _default("min_prompt")
    calibration: Any = _default("calibration")
    denoise: Any = _default("denoise")
    local_experts: Any = _default("local_experts")
    renditions: Any = _default("renditions")

    def __post_init__(self):
        self.window = positive_int(self.window, "window")
        if self.features not in FEATURE_KINDS:
            raise ValueError(f"features must be one of {FEATURE_KINDS}, got {self.features!r}")
        self.lengthscale = positive(self.lengthscale, "lengthscale")
        self.outputscale = positive(self.outputscale, "outputscale")
        self.noise = positive(self.noise, "noise")
        TrainSettings.parse(self.train)
        parse_local_experts(self.local_experts)
        self.heading_samples = positive_int(self.heading_samples, "heading_samples")
        self.stop_tolerance = positive(self.stop_tolerance, "stop_tolerance")
        if self.stop_phase is not None and not 0.0 <= float(self.stop_phase) <= 1.0:
            raise ValueError(f"stop_phase must be in [0, 1] or None, got {self.stop_phase!r}")
        self.max_steps_factor = positive(self.max_steps_factor, "max_steps_factor")
        if self.stop_recover is not None and not (
                isinstance(self.stop_recover, (int, float)) and not isinstance(self.stop_recover, bool)
                and (self.stop_recover == 0 or 1.0 <= self.stop_recover < math.inf)):
            raise ValueError("stop_recover must be a factor >= 1, or 0 / None (never), "
                             f"got {self.stop_recover!r}")
        if self.min_prompt is not None:
            self.min_prompt = positive_int(self.min_prompt, "min_prompt", minimum=2)
        self.extrapolation_guard = _guard_settings(self.extrapolation_guard)
        self.renditions = _rendition_settings(self.renditions)


def _guard_settings(spec) -> dict | None:
    """``extrapolation_guard``: None or False (off; a keyword None means "not set", so
    ``GeoGP(extrapolation_guard=False)`` turns it off), or ``{"ignore_below", "track_below",
    "full_at"}``, doubt fractions in (0, 1] with ignore_below < full_at (``ValueError``
    otherwise)."""
    spec = plain(spec)
    if spec is None or spec is False:
        return None
    keys = ("ignore_below", "track_below", "full_at")
    if not isinstance(spec, dict) or set(spec) != set(keys):
        raise ValueError("extrapolation_guard must be None, False or {ignore_below, "
                         f"track_below, full_at}}, got {spec!r}")
    out = {}
    for key in keys:
        value = positive(spec[key], f"extrapolation_guard.{key}")
        if value > 1:
            raise ValueError(f"extrapolation_guard.{key} is a fraction of the prior variance, "
                             f"must be <= 1, got {value!r}")
        out[key] = float(value)
    if out["ignore_below"] >= out["full_at"]:
        raise ValueError("extrapolation_guard.ignore_below must be below full_at, got "
                         f"{out['ignore_below']!r} >= {out['full_at']!r}")
    return out


def _rendition_settings(spec) -> dict:
    """``renditions``: ``{"temperature": τ > 0, "calibration": a tube calibration (name or
    dict, p2a.uncertainty)}`` (``ValueError`` otherwise)."""
    spec = plain(spec)
    if not isinstance(spec, dict) or set(spec) != {"temperature", "calibration"}:
        raise ValueError(f"renditions must be {{temperature, calibration}}, got {spec!r}")
    from p2a.renditions import rendition_calibration

    rendition_calibration(spec["calibration"], 2**31)   # a bad name fails here, not at a prediction
    return {"temperature": positive(spec["temperature"], "renditions.temperature"),
            "calibration": spec["calibration"]}


_HYDRA_KEYS = ("_target_", "_recursive_", "_convert_", "_partial_")


def config_from(spec=None, **overrides) -> GeoGPConfig:
    """A :class:`GeoGPConfig` from a preset name, a dict / OmegaConf node, or keywords.

    A dict may name a ``preset`` to start from; Hydra's ``_target_``-style keys are ignored,
    ``None`` values mean "not set", and an entry of the ``conf/model`` group (which wraps the
    model as ``{name, label, ..., model: {_target_: p2a.GeoGP, ...}}``) gives its ``model``.
    """
    spec = plain(spec)
    if isinstance(spec, GeoGPConfig):  # complete already: its None values are settings
        return GeoGPConfig(**{**copy.deepcopy(asdict(spec)), **plain(overrides)})
    if spec is None:
        spec = {}
    if isinstance(spec, str):
        spec = {"preset": spec}
    if not isinstance(spec, dict):
        raise ValueError(f"GeoGP config must be a preset name or a mapping, got {type(spec).__name__}")
    if isinstance(spec.get("model"), dict):  # a conf/model group entry
        spec = spec["model"]
    spec = {k: v for k, v in {**spec, **plain(overrides)}.items()
            if k not in _HYDRA_KEYS and v is not None}
    preset = spec.pop("preset", None)
    if preset is not None:
        if preset not in PRESETS:
            raise ValueError(f"unknown GeoGP preset {preset!r}; known: {sorted(PRESETS)}")
        spec = {**PRESETS[preset], **spec}
    known = {f.name for f in fields(GeoGPConfig)}
    unknown = sorted(set(spec) - known)
    if unknown:
        raise ValueError(f"unknown GeoGP settings {unknown}; known: {sorted(known)}")
    return GeoGPConfig(**spec)


def config_of_state(stored: dict) -> GeoGPConfig:
    """The :class:`GeoGPConfig` a checkpoint stored, every field as it was saved — a None
    stays None (:func:`config_from` reads None as "not set" and would put the default
    back, so a ``paper`` skill would come back with the default's stopping rules). Fields
    that a checkpoint from an older version lacks take today's defaults."""
    if not isinstance(stored, dict):
        raise ValueError(f"checkpoint config must be a mapping, got {type(stored).__name__}")
    known = {f.name for f in fields(GeoGPConfig)}
    unknown = sorted(set(stored) - known)
    if unknown:
        raise ValueError(f"checkpoint config holds unknown GeoGP settings {unknown}")
    return GeoGPConfig(**copy.deepcopy(dict(stored)))


class GeoGP:
    """Geometry-invariant one-shot GP skill model.

    >>> from p2a.data import load_demo
    >>> from p2a.geometry import Similarity
    >>> demo = load_demo("alpha")                       # (T, 2) metres at 20 Hz
    >>> model = GeoGP(alignment="procrustes").fit(demo)
    >>> moved = Similarity(1.5, 0.7, [0.3, -0.1]).apply(demo[:len(demo) // 2])
    >>> pred = model.predict(moved)                     # the rest, in the prompt's frame
    >>> pred.positions.shape[1], pred.std.shape[1], pred.stop_reason in ("converged", "max_steps")
    (2, 3, True)
    """

    def __init__(self, config=None, **fields_):
        self.config = config_from(config, **fields_)
        c = self.config
        spec = plain(c.alignment)
        spec = {"name": spec} if isinstance(spec, str) else spec
        if isinstance(spec, dict) and spec.get("name") == "paper":
            spec = {"heading_samples": c.heading_samples, **spec}  # the model's heading count
        self.alignment = make_alignment(spec)
        self.calibration = load_calibration(plain(c.calibration))
        self.demo: np.ndarray | None = None
        self.others: list[GeoGP] = []     # one-rendition models of renditions 2..K (few-shot)

    @classmethod
    def from_config(cls, cfg=None, **overrides) -> GeoGP:
        """Build from a Hydra / OmegaConf node, a dict of fields, or a preset name."""
        return cls(config_from(cfg, **overrides))

    # ------------------------------------------------------------------ fit
    @property
    def min_demo(self) -> int:
        return self.config.window + 5

    @property
    def min_prompt(self) -> int:
        return max(self.config.min_prompt or self.config.window, self.config.heading_samples + 1, 3)

    def fit(self, demo, *, _gp_state=None, _other_states=None) -> GeoGP:
        """Learn from one demonstration ``demo`` (T, d), d = 2 or 3, or from a list of K
        renditions of one skill (each (T_k, d), any lengths, placements, scales and
        rotations, all of one d): rendition 1 is fitted as a single demonstration is, and each
        further one gets a one-rendition model of its own (:attr:`others`; :meth:`predict`
        combines them, :mod:`p2a.renditions`). Returns ``self``; on bad input raises
        ``ValueError`` (naming the rendition) and leaves the model as it was."""
        renditions = split_renditions(demo)
        if len(renditions) > 1:
            from p2a.renditions import check_renditions

            checked = check_renditions(renditions, self.min_demo)
            states = _other_states or [None] * (len(checked) - 1)
            others = [GeoGP(self.config)._fit_one(r, s) for r, s in zip(checked[1:], states)]
            self._fit_one(checked[0], _gp_state)
            self.others = others
            return self
        self._fit_one(renditions[0], _gp_state)
        self.others = []
        return self

    def _fit_one(self, demo, _gp_state=None) -> GeoGP:
        c = self.config
        demo = as_trajectory(demo, "demonstration", min_len=1)
        if len(demo) < self.min_demo:
            raise ValueError(f"demonstration too short: {len(demo)} samples, window={c.window} "
                             f"needs at least {self.min_demo}")
        require_moving(demo, "demonstration")
        axes = start_frame(demo, c.heading_samples)
        r, _ = direction_features(demo, demo[0], axes)
        frame = FeatureFrame(demo[0].copy(), axes, float(r.max()))
        xi = frame.encode(demo)
        X, Y = dataset(xi, c.window, c.features)
        gp = GPModelSet(c.kernel, c.lengthscale, c.outputscale, c.noise, c.train,
                        c.standardise_targets, c.ard, c.local_experts).fit(X, Y, raw_state=_gp_state)
        layout = FeatureLayout(demo.shape[1], c.features)
        self.end_phase = end_phase(demo, c.stop_tolerance * frame.r_max, c.stop_phase,
                                   c.stop_past_visits)
        self.demo, self.frame, self.gp, self.layout = demo, frame, gp, layout
        return self

    @property
    def dim(self) -> int:
        """The dimension d of the demonstration (2 or 3); prompts must have the same."""
        self._require_fit()
        return self.demo.shape[1]

    @property
    def fitted(self) -> bool:
        return self.demo is not None

    def _require_fit(self):
        if not self.fitted:
            raise ValueError("GeoGP is not fitted: call fit(demo) first")

    # ------------------------------------------------------------------ predict
    def check_prompt(self, prompt) -> np.ndarray:
        """Validate a prompt (k, d) — d the demonstration's — and return it as float64."""
        prompt = as_trajectory(prompt, "prompt", min_len=1, dim=self.dim if self.fitted else None)
        if len(prompt) < self.min_prompt:
            raise ValueError(f"prompt too short: {len(prompt)} samples, window={self.config.window}"
                             f" needs at least {self.min_prompt}")
        require_moving(prompt, "prompt")
        return prompt

    def align(self, prompt):
        """The alignment strategy's result for ``prompt`` (validated)."""
        self._require_fit()
        return self.alignment.align(self.demo, self.check_prompt(prompt))

    def learn(self, demo) -> GeoGP:
        """Add one rendition ``demo`` (T, d) of the skill, keeping the fitted ones; returns
        ``self``. ``ValueError`` naming the rendition (and the model as it was) on bad input.

        >>> from p2a.data import load_demo
        >>> model = GeoGP().fit(load_demo("s")).learn(1.2 * load_demo("s")[::2])
        >>> len(model.renditions)
        2
        """
        from p2a.renditions import check_renditions

        self._require_fit()
        checked = check_renditions(self.renditions + [demo], self.min_demo)
        self.others = self.others + [GeoGP(self.config).fit(checked[-1])]   # a new list: copies keep theirs
        return self

    @property
    def renditions(self) -> list[np.ndarray]:
        """The demonstrations the skill was learned from (K ≥ 1), rendition 1 first."""
        self._require_fit()
        return [self.demo] + [m.demo for m in self.others]

    def predict(self, prompt, max_steps: int | None = None, stop: bool = True, *,
                alignment=None) -> Prediction:
        """The rest of the skill from ``prompt`` (k, d), in the prompt's frame; with several
        renditions, every rendition's continuation weighed by how well it explains the prompt
        (:func:`p2a.renditions.combine`). See :meth:`predict_one` for the rollout."""
        if self.others:
            from p2a.renditions import combine, rendition_calibration

            self._require_fit()
            prompt = self.check_prompt(prompt)
            preds = [m.predict_one(prompt, max_steps, stop) for m in [self] + self.others]
            spec = self.config.renditions
            return combine(preds, prompt, spec["temperature"],
                           rendition_calibration(spec["calibration"], len(preds)))
        return self.predict_one(prompt, max_steps, stop, alignment=alignment)

    def predict_one(self, prompt, max_steps: int | None = None, stop: bool = True, *,
                    alignment=None) -> Prediction:
        """Predict the rest of the skill from ``prompt`` (k, d), in the prompt's frame.

        Rolls out until the stopping rule fires (``stop=True``): E_σ ≥ √3 σn and E_d ≤ δ_d,
        where E_σ is the norm of the 1 + d predictive std (latent + noise, in the GP's units),
        E_d the distance to the demo's final point mapped into the prompt frame and
        δ_d = stop_tolerance × (scale × the demo's largest radius). Because the predictive
        std never falls below σn, the σ-test is a floor; E_d decides. The end test is armed
        only once the path (prompt or prediction) has been more than 2 δ_d from the end
        point, so closed shapes that start at their end are not stopped at once. With
        ``stop_at_closest`` the rollout goes on inside the δ_d ball while it still gets closer
        to the end point and stops at the closest approach (the paper stops on entering it);
        with ``land_on_end`` a converged prediction then ends on the end point itself, by a
        straight approach at the last steps' spacing (its samples carry the last sample's
        std), so it is not up to δ_d short.
        ``max_steps`` caps the number of predicted samples; without it the rollout is
        guarded at max_steps_factor × demo length (demo-pace steps).
        With ``retime`` a prompt drawn faster or slower than the demo (k prompt samples
        matched to L demo samples) is resampled to L samples at the demo prefix's arc-length
        fractions before the rollout, so the GP's windows see the demo's pace, and the
        prediction is resampled back to the prompt's pace (k/L samples per demo sample).
        ``alignment`` reuses an :class:`~p2a.geometry.Alignment` already found for this
        prompt (as :meth:`SkillLibrary.complete` does after classifying).
        With ``denoise`` a prompt whose sample noise (beyond the matched demo prefix's own
        roughness, :func:`prompt_noise`) exceeds a fraction of its step is smoothed
        (Savitzky–Golay) before the rollout; exact and clean prompts are used as they are.
        """
        self._require_fit()
        c = self.config
        prompt = self.check_prompt(prompt)
        guard = int(np.ceil(c.max_steps_factor * len(self.demo)))  # in demo-pace steps
        if max_steps is not None:
            max_steps = positive_int(max_steps, "max_steps")
        # Work relative to the prompt's first sample: a far-off prompt then loses no digits
        # to its offset, which a long rollout would amplify (equivariance to 1e-6).
        origin = prompt[0].copy()
        shift = Similarity.shift(origin)
        rel = prompt - origin
        found, T_rel, local, retimed = self._in_demo_frame(rel, shift, alignment)
        rate = len(prompt) / found.matched_length if retimed else 1.0
        steps = guard if max_steps is None else int(np.ceil(max_steps / rate))
        hist = self.frame.encode(local)
        positions, stds, pos_var, reason = self._rollout(
            hist, T_rel, steps, stop, guarded=max_steps is None,
            phase=found.matched_start + found.matched_length - c.window)
        positions, stds, pos_var, reason = self._at_prompt_pace(
            (positions, stds, pos_var), reason, rel[-1], rate if retimed else None,
            guard if max_steps is None else max_steps, max_steps is not None,
            T_rel.apply(self.demo[-1]))
        T = shift.compose(T_rel)
        delta_d, delta_sigma = self._thresholds(T)
        info = dict(found.info)
        info.update(residual=found.residual, score=found.score, matched_length=found.matched_length,
                    matched_start=found.matched_start, pace=rate,
                    delta_d=delta_d, delta_sigma=delta_sigma, calibration=self.calibration.name)
        inputs = TubeInputs.build(rel, positions, found.residual, np.sqrt(np.cumsum(pos_var)))
        return Prediction(positions + origin, stds, reason, T, info, inputs, self.calibration)

    def _in_demo_frame(self, rel: np.ndarray, shift: Similarity, alignment):
        """The prompt (relative to its first sample, ``shift`` undoing that) aligned with the
        demo (or by the ``alignment`` given), mapped into the demo's frame, denoised and —
        with ``retime`` — resampled like the matched demo segment. Returns the alignment,
        the demo → relative-prompt similarity, the local prompt and whether it was retimed."""
        c = self.config
        if alignment is None:
            found = self.alignment.align(self.demo, rel)
            T_rel = found.transform
        else:
            found = alignment
            T_rel = shift.inverse().compose(found.transform)
        local = T_rel.inverse().apply(rel)
        L, a0 = found.matched_length, found.matched_start
        local, _ = _denoise(local, self.demo[a0:a0 + max(L, 3)], c.denoise)
        retimed = c.retime and L >= self.min_prompt
        if retimed:  # also when k == L: the windows are sensitive to the sampling phase
            local = _resample_like(local, self.demo[a0:a0 + L])
        return found, T_rel, local, retimed

    def _at_prompt_pace(self, rollout, reason: str, last, rate, cap: int, capped: bool, end):
        """The rollout's (positions, stds, pos_var) resampled back to the prompt's pace (``rate``
        k/L; None: not retimed), cut to the caller's ``cap`` when ``capped``, and — converged,
        with ``land_on_end`` — finished on the ``end`` point within ``cap`` samples."""
        positions, stds, pos_var = rollout
        if rate is not None:
            positions, stds, pos_var = _retime(last, positions, stds, pos_var, rate)
        if capped and len(positions) > cap:  # retiming overshot the cap
            positions, stds, pos_var = positions[:cap], stds[:cap], pos_var[:cap]
            reason = "max_steps"
        if self.config.land_on_end and reason == "converged" and len(positions):
            positions, stds, pos_var = _land(last, positions, stds, pos_var, end,
                                             cap - len(positions))
        return positions, stds, pos_var, reason

    def _thresholds(self, T) -> tuple[float, float]:
        """δ_d (prompt units) and δ_σ = √3 σn (the GP's units) for the similarity ``T``."""
        return (self.config.stop_tolerance * T.scale * self.frame.r_max,
                float(np.sqrt(3 * self.gp.noise_variance.mean())))

    def _rollout(self, hist: np.ndarray, T, max_steps: int, stop: bool, guarded: bool = False,
                 phase: int | None = None):
        """Roll the features forward from ``hist`` (k, 1 + d): each step (FeatureStep) is
        decoded (PositionDecoder) for the stopping rule (EndTest); the variances of all the
        steps' inputs are computed at once afterwards (position_variance). ``phase``: the
        training window the alignment matched the prompt's end to (local experts start there)."""
        c, w, gp, layout = self.config, self.config.window, self.gp, self.layout
        decoder = PositionDecoder(self.frame, T)
        end = T.apply(self.demo[-1])
        delta_d, delta_sigma = self._thresholds(T)
        prompt_pts = decoder.many(hist)
        end_test = EndTest(
            delta_d, delta_sigma, armed=bool(np.any(np.linalg.norm(prompt_pts - end, axis=1) > 2 * delta_d)),
            phase_at=self.end_phase,
            window=w, at_closest=c.stop_at_closest, enabled=stop,
            recover=c.stop_recover if guarded and stop else None)
        zeta = np.empty((len(hist) + max_steps, layout.n_zeta))
        zeta[:len(hist)] = layout.zeta(hist)
        n = len(hist)
        out = np.empty((max_steps, layout.dim))
        xi = np.empty((max_steps, layout.n_xi))
        stepper = gp.predictor.stepper(phase)
        guard = None if c.extrapolation_guard is None else ReplayGuard(
            self.frame, self.demo, w, **c.extrapolation_guard)
        step = FeatureStep(stepper, layout, gp.y_scale, gp.y_mean, c.renormalise, guard)
        prev = hist[-1].copy()
        reason, h = "max_steps", 0
        inputs = np.empty((max_steps, layout.inputs(w)))
        while h < max_steps:
            inputs[h] = zeta[n - w:n].ravel()
            nxt, nearest = step(inputs[h], prev)
            layout.zeta_one(nxt, prev, zeta[n])
            n, prev = n + 1, nxt
            xi[h] = nxt
            out[h] = p = decoder.one(nxt)
            h += 1
            # E_σ = ‖σ_latent² + σn²‖ ≥ ‖σn‖ = δ_σ for every sample (the latent variance is
            # ≥ 0), so the σ part of the rule never binds (δ_σ is passed as E_σ, its lower
            # bound, so no rounding can make it bind) and the variances can wait.
            verdict = end_test.step(math.dist(p, end), delta_sigma, nearest)
            if verdict != EndTest.GO:
                if verdict == EndTest.STOP_BEFORE:
                    h -= 1
                reason = "converged"
                break
        if reason == "max_steps" and end_test.recovered is not None:
            h, reason = end_test.recovered + 1, "converged"
        if h:
            stds = np.sqrt(stepper.variance(inputs[:h])) * gp.y_scale
        else:
            stds = np.empty((0, layout.n_xi))
        pos_var = position_variance(stds, xi[:h, 0], decoder.scale)
        return out[:h].copy(), stds, pos_var, reason

    # ------------------------------------------------------------------ checkpoints
    def state(self) -> dict:
        """Checkpoint payload (plain containers and tensors only)."""
        self._require_fit()
        state = {"config": checkpoint.plain_config(asdict(self.config)),
                 "demo": checkpoint.to_tensor(self.demo),
                 "gp": self.gp.raw_state()}
        if self.others:   # a checkpoint of one rendition has no such key (and older ones neither)
            state["renditions"] = [{"demo": checkpoint.to_tensor(m.demo), "gp": m.gp.raw_state()}
                                   for m in self.others]
        return state

    @classmethod
    def from_state(cls, state: dict) -> GeoGP:
        try:
            model = cls(config_of_state(state["config"]))
            others = list(state.get("renditions", []))
            demos = [checkpoint.to_numpy(state["demo"])] + [checkpoint.to_numpy(o["demo"]) for o in others]
            return model.fit(demos if others else demos[0], _gp_state=dict(state["gp"]),
                             _other_states=[dict(o["gp"]) for o in others] or None)
        except (KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"checkpoint holds no valid GeoGP state: {exc!r}") from None

    def save(self, path) -> None:
        """Write one versioned checkpoint file atomically (temp file + rename)."""
        checkpoint.save(path, "GeoGP", self.state())

    @classmethod
    def load(cls, path) -> GeoGP:
        """Load a checkpoint written by :meth:`save` (``torch.load(weights_only=True)``)."""
        return cls.from_state(checkpoint.load(path, "GeoGP"))

    def __repr__(self):
        state = f"fitted on {len(self.demo)} samples" if self.fitted else "not fitted"
        if self.fitted and self.others:
            state = f"fitted on {len(self.others) + 1} renditions"
        return f"GeoGP({state}, alignment={self.alignment.name!r}, window={self.config.window})"


def split_renditions(demo) -> list:
    """``demo`` as a list of renditions: a list or tuple of (T, d) arrays stays a list, one
    array (or nested list of points) becomes a list of one; ``ValueError`` for an empty list."""
    if isinstance(demo, (list, tuple)) and len(demo) and all(np.ndim(r) == 2 or hasattr(r, "detach")
                                                              and r.dim() == 2 for r in demo):
        return list(demo)
    if isinstance(demo, (list, tuple)) and not len(demo):
        raise ValueError("no demonstration: the list of renditions is empty")
    return [demo]


def _land(last_prompt, positions, stds, pos_var, end, room: int):
    """A converged prediction finished on ``end`` (rollout.approach_end); the samples added
    carry the last predicted sample's std and positional variance."""
    extra = approach_end(np.vstack([last_prompt[None], positions]), end, room)
    return (np.vstack([positions, extra]), np.vstack([stds, np.repeat(stds[-1:], len(extra), axis=0)]),
            np.concatenate([pos_var, np.repeat(pos_var[-1:], len(extra))]))


def prompt_noise(points: np.ndarray, reference: np.ndarray) -> float:
    """Sample noise std (per coordinate) of ``points`` (k, d) beyond the roughness of the
    smooth ``reference`` it was matched to (both in the demo frame): i.i.d. noise of std σ
    adds 6σ² per coordinate to the variance of second differences. Compared per unit of
    step length squared, so a prompt drawn at another pace is judged alike."""
    def rough(x):
        if len(x) < 4:
            return 0.0, 0.0
        d1 = np.linalg.norm(np.diff(x, axis=0), axis=1)
        d2 = np.sum(np.diff(x, 2, axis=0) ** 2, axis=1)
        return float(np.mean(d2)), float(np.median(d1))
    rp, sp = rough(points)
    rr, sr = rough(reference)
    if sp <= 0 or sr <= 0:
        return 0.0
    excess = rp - rr * (sp / sr) ** 4   # curvature part scales with step⁴
    return float(np.sqrt(max(excess, 0.0) / 12.0))


def _denoise(local: np.ndarray, reference: np.ndarray, spec) -> tuple[np.ndarray, float]:
    """Savitzky–Golay smoothing of a prompt whose sample noise exceeds ``spec["threshold"]``
    of its step length (exact or clean prompts are left exactly as they are)."""
    if not spec:
        return local, 0.0
    sigma = prompt_noise(local, reference)
    step = float(np.median(np.linalg.norm(np.diff(local, axis=0), axis=1)))
    if step <= 0 or sigma <= spec["threshold"] * step:
        return local, sigma
    n = min(int(spec["window"]) | 1, len(local) - (1 - len(local) % 2))
    if n <= spec["order"]:
        return local, sigma
    return savgol_filter(local, n, int(spec["order"]), axis=0, mode="interp"), sigma


def _resample_like(points: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Resample ``points`` (k, d) to ``len(reference)`` samples at the same arc-length
    fractions as ``reference``'s samples: the curve keeps its shape and takes on the
    reference's pace (the correspondence Procrustes alignment matched them by)."""
    s_ref, s_pts = arc_length(reference), arc_length(points)
    u = s_ref / s_ref[-1] * s_pts[-1]
    return np.stack([np.interp(u, s_pts, points[:, j]) for j in range(points.shape[1])], axis=1)


def _retime(start, positions, stds, pos_var, rate):
    """A rollout at the demo's pace -> the prompt's pace (``rate`` samples per demo sample).
    Index 0 is the prompt's last point; predicted step h sits at demo time h."""
    H = len(positions)
    n = int(np.floor(H * rate + 1e-9))
    if H == 0 or n == 0:
        return positions[:0], stds[:0], pos_var[:0]
    t = np.arange(1, n + 1) / rate
    idx = np.arange(H + 1)
    path = np.vstack([start, positions])
    out = np.stack([np.interp(t, idx, path[:, j]) for j in range(path.shape[1])], axis=1)
    sd = np.stack([np.interp(t, idx[1:], stds[:, j]) for j in range(stds.shape[1])], axis=1)
    # pos_var holds per-step increments of a cumulative variance: interpolate the cumulative
    cum = np.concatenate([[0.0], np.cumsum(pos_var)])
    return out, sd, np.diff(np.concatenate([[0.0], np.interp(t, idx, cum)]))
