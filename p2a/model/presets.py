"""GeoGP's settings: the preset table, :class:`GeoGPConfig` and its parsing.
"""

from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass, field, fields
from typing import Any

import numpy as np

# imported with the module, not at the first noisy prompt: the first import takes ~0.5 s,
# which a takeover would otherwise pay in its latency
from p2a.config import plain
from p2a.gp.experts import parse_local_experts
from p2a.gp.training import TrainSettings
from p2a.model.features import FEATURE_KINDS
from p2a.validation import positive, positive_int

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
        # hyperparameters from the demo: MAP under a lengthscale prior (p2a.gp.training.TrainSettings)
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
        # a rollout that ran to the guard all the same is cut back to its first sample whose
        # nearest training window is the demo's last: the end by the rollout's own phase, for a
        # prompt whose drawing ends elsewhere than the demo's end point maps to (stop reason
        # "phase_end"; False: it stays a max_steps prediction)
        "stop_phase_end": True,
        "stop_phase": 0.9,                # arm the end test once the rollout's nearest demo
                                          # window is this far through the demo (None: never)
        "stop_past_visits": True,         # and past the demo's own last earlier pass by its
                                          # end point (p2a.model.rollout.end_phase)
        "max_steps_factor": 1.5,          # max_steps guard = factor × demo length
        # where the GP's doubt (latent / prior variance) passes track_below, the rollout's
        # phase runs on by itself; above ignore_below the step blends into the demo's own,
        # all of it at full_at (p2a.model.rollout.ReplayGuard; None / False: the GP's step always)
        "extrapolation_guard": {"ignore_below": 0.002, "track_below": 0.02, "full_at": 0.03},
        "min_prompt": None,               # fewest prompt samples accepted (None: 3, or the
                                          # paper alignment's heading_samples + 1)
        "calibration": "default",         # tube calibration (p2a.uncertainty): name or dict
        # smooth a prompt whose sample noise exceeds threshold × its step (None: never)
        "denoise": {"threshold": 0.1, "window": 9, "order": 3},
        # above this many training windows, local exact GPs along the demo (p2a.gp.experts), each
        # shorter than the gap between a repeated letter's two passes in a long word
        "local_experts": {"above": 1500, "size": 100, "overlap": 25},
        # several renditions: their continuations weighed by a softmax at this temperature
        # over their alignment scores plus tempo_weight × their tempo misfit; their tube
        # calibrated on few-shot cases (p2a.model.renditions)
        "renditions": {"temperature": 0.01, "tempo_weight": 0.3, "calibration": "few_shot"},
        # whether a prompt fits the skill (Prediction.fits; its misfit is the alignment's residual,
        # Prediction.misfit): not where the misfit exceeds misfit_threshold, nor where it exceeds
        # mirror_check's floor and is over its ratio times the misfit of the prompt mirrored (a
        # mirrored prompt; GeoGP.fit_verdict). A flag changes nothing else in the prediction;
        # None / False: never flagged. Chosen above every unmirrored prompt of the LASA benchmark
        # (26 single-shape sets, 20/30/50 %, jitter 0 and 0.5 mm), the few-shot protocol (K = 2, 3)
        # and the shape corpus's exact prefixes: misfit at most 0.042 (p99 0.028), so 0.06 is
        # 1.4x that; misfit over the mirror image's at most 6.9 (where the misfit is over the
        # floor), so a ratio of 10 is 1.4x that. They flag every mirrored prompt of the bundled
        # demos (54 / 54, prefixes of 10-90 %) and 45 % of the mirrored LASA prompts: the rest fit
        # their mirror image as well as the skill (nearly straight starts), which no rule that
        # spares the unmirrored prompts can tell apart.
        "misfit_threshold": 0.06,
        "mirror_check": {"ratio": 10.0, "floor": 0.004},
        # also align the prompt by improper similarities (mirrored): the better of both fits
        # (a mirrored prompt then predicts as an unmirrored one does; mirror_check is moot)
        "reflections": False,
    },
}
PRESETS["paper"] = {
    **PRESETS["default"],
    "ard": True, "train": False, "standardise_targets": False, "alignment": "paper",
    "renormalise": False, "retime": False, "stop_at_closest": False, "land_on_end": False,
    "stop_recover": None, "stop_phase_end": False, "stop_phase": None, "stop_past_visits": False,
    "extrapolation_guard": None,
    "calibration": "paper", "denoise": None, "local_experts": None,
    "misfit_threshold": None, "mirror_check": None,
}
# The default with segment alignment, for prompts that may start part-way through a skill:
# the prompt is matched to any demo segment and the rollout continues from its end. Coarse to
# fine (a 16-point pass over every 8th start, the 2 best skills refined); docs/results.md,
# *Prompts that start mid-skill*, has its speed and accuracy. Not the default: on the LASA dev
# half it classifies prefix prompts worse (other skills' segments fit too) and continues them
# a little worse.
# Its tempo prior is the default's range of 1.5, without the wider tempo range and ten times
# as heavy (pace_weight 3, chosen on the dev half's mid-skill prompts): with start and length
# both free, the segment of a length near the prompt's (in samples) is the likelier match.
# So a segment prompt must be drawn at about the demo's pace (within 1.5x).
PRESETS["segments"] = {
    **PRESETS["default"],
    "alignment": {"name": "procrustes", "segments": True, "pace_range": 1.5, "pace_weight": 3.0,
                  "coarse_points": 16, "start_stride": 8, "refine_top": 2},
}
# The default with a relative tempo prior, for prompts drawn at a pace of their own (other
# people; docs/people.md): prefixes of k/6 … 6k samples for a k-sample prompt, each fitted by
# (its residual + 0.001) × (1 + 3·log²(L/k)), and scored by the residual alone, so a skill's
# score does not depend on the prompt's pace. Not the default: on LASA, where every prompt
# is drawn at the demonstrator's own pace, that pace tells shapes apart, and without it the
# open-set rule commits far fewer known prompts (docs/people.md, "Pace").
# Its tubes are calibrated on other people's drawings (Omniglot's dev half, ``people`` and
# ``people_<K>``; python -m experiments.people half=dev sections=[calibrate]).
PRESETS["people"] = {
    **PRESETS["default"],
    "alignment": {"name": "procrustes", "pace_range": 1.5, "relative_pace": 3.0,
                  "tempo_range": 6.0, "coarse_points": 32, "refine_top": 8},
    "calibration": "people",
    "renditions": {**PRESETS["default"]["renditions"], "calibration": "people"},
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
    stop_phase_end: bool = _default("stop_phase_end")
    stop_phase: float | None = _default("stop_phase")
    stop_past_visits: bool = _default("stop_past_visits")
    max_steps_factor: float = _default("max_steps_factor")
    extrapolation_guard: Any = _default("extrapolation_guard")
    min_prompt: int | None = _default("min_prompt")
    calibration: Any = _default("calibration")
    denoise: Any = _default("denoise")
    local_experts: Any = _default("local_experts")
    renditions: Any = _default("renditions")
    misfit_threshold: float | None = _default("misfit_threshold")
    mirror_check: Any = _default("mirror_check")
    reflections: bool = _default("reflections")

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
        self.misfit_threshold = _misfit_threshold(self.misfit_threshold)
        self.mirror_check = _mirror_settings(self.mirror_check)
        if not isinstance(self.reflections, (bool, np.bool_)):
            raise ValueError(f"reflections must be True or False, got {self.reflections!r}")
        self.reflections = bool(self.reflections)
def _misfit_threshold(value) -> float | None:
    """``misfit_threshold``: a finite number > 0, or None / False (never flagged; a keyword
    None means "not set", so ``GeoGP(misfit_threshold=False)`` turns it off)."""
    value = plain(value)
    if value is None or value is False:
        return None
    return positive(value, "misfit_threshold")
def _mirror_settings(spec) -> dict | None:
    """``mirror_check``: None or False (off), or ``{"ratio": ≥ 1, "floor": ≥ 0}``, both finite
    (``ValueError`` otherwise)."""
    spec = plain(spec)
    if spec is None or spec is False:
        return None
    if not isinstance(spec, dict) or set(spec) != {"ratio", "floor"}:
        raise ValueError(f"mirror_check must be None, False or {{ratio, floor}}, got {spec!r}")
    ratio = positive(spec["ratio"], "mirror_check.ratio")
    if ratio < 1:
        raise ValueError(f"mirror_check.ratio must be >= 1, got {spec['ratio']!r}")
    floor = spec["floor"]
    if (isinstance(floor, (bool, np.bool_)) or not isinstance(floor, (int, float, np.floating))
            or not (math.isfinite(floor) and floor >= 0)):
        raise ValueError(f"mirror_check.floor must be a finite number >= 0, got {floor!r}")
    return {"ratio": float(ratio), "floor": float(floor)}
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
    dict, p2a.uncertainty), "tempo_weight": ≥ 0 (optional: the default's when left out, as
    in checkpoints saved before it existed)}`` (``ValueError`` otherwise)."""
    spec = plain(spec)
    if (not isinstance(spec, dict) or not {"temperature", "calibration"} <= set(spec)
            or set(spec) - {"temperature", "calibration", "tempo_weight"}):
        raise ValueError(f"renditions must be {{temperature, calibration[, tempo_weight]}}, got {spec!r}")
    from p2a.model.renditions import rendition_calibration

    rendition_calibration(spec["calibration"], 2**31)   # a bad name fails here, not at a prediction
    tempo = spec.get("tempo_weight", PRESETS["default"]["renditions"]["tempo_weight"])
    if (isinstance(tempo, bool) or not isinstance(tempo, (int, float))
            or not (math.isfinite(tempo) and tempo >= 0)):
        raise ValueError(f"renditions.tempo_weight must be a finite number >= 0, got {tempo!r}")
    return {"temperature": positive(spec["temperature"], "renditions.temperature"),
            "tempo_weight": float(tempo), "calibration": spec["calibration"]}
_HYDRA_KEYS = ("_target_", "_recursive_", "_convert_", "_partial_")
def config_from(spec=None, **overrides) -> GeoGPConfig:
    """A :class:`GeoGPConfig` from a preset name, a dict / OmegaConf node, or keywords.

    A dict may name a ``preset`` to start from; Hydra's ``_target_``-style keys are ignored,
    ``None`` values mean "not set", and an entry of the ``conf/model`` group (which wraps the
    model as ``{name, label, ..., model: {_target_: p2a.GeoGP, ...}}``) gives its ``model``.

    >>> config_from("paper").window, config_from(window=5).window
    (10, 5)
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
