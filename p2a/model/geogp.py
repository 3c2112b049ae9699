"""GeoGP: geometry-invariant one-shot GP prediction (the paper's §III; docs/method.md).

The same code serves planar (T, 2) and spatial (T, 3) skills. fit: the demonstration's
direction features about its first sample (directions in its start frame — in the plane,
angles from its start heading —, radii over its largest radius; :mod:`p2a.model.features`) ->
sliding windows -> 1 + d GPs on the per-step feature increments. predict: an alignment
strategy finds the similarity T mapping the demo frame onto the prompt; the prompt, mapped
back by T⁻¹, is encoded in the demo's feature frame; the GPs roll the features forward
(windows slide over predicted features once the prompt is used up, and a prompt shorter than
the window is completed by the demo's own next samples, :meth:`GeoGP._completed_lane`;
:mod:`p2a.model.rollout`); each predicted feature is decoded exactly (p = p0 + F r̄ u, F the
start frame, u the unit direction; in the plane u = [cos θ̄, sin θ̄]) and mapped by T into
the prompt's frame. Because every quantity the rollout sees is invariant,
predict(s·R·prompt + t) = s·R·predict(prompt) + t for any rotation R of the plane or of space.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

# imported with the module, not at the first noisy prompt: the first import takes ~0.5 s,
# which a takeover would otherwise pay in its latency
from p2a import checkpoint
from p2a.alignment.base import make_alignment
from p2a.alignment.procrustes import ReflectingAlignment, mirror
from p2a.config import plain
from p2a.drawing import Drawing, as_drawing
from p2a.geometry.paths import direction_features, start_frame
from p2a.geometry.similarity import Similarity
from p2a.gp.model_set import GPModelSet
from p2a.model.batched import RolloutLane, roll_out
from p2a.model.features import FeatureFrame, FeatureLayout, dataset
from p2a.model.presets import config_from, config_of_state
from p2a.model.rollout import (
    denoise,
    end_phase,
    land,
    resample_like,
    retime,
)
from p2a.prediction import Prediction
from p2a.uncertainty import TubeInputs, load_calibration
from p2a.validation import as_trajectory, counted, positive_int, require_moving


@dataclass
class _Plan:
    """One rendition's prediction of a prompt up to its rollout (:meth:`GeoGP._plan`): the
    prompt's first sample ``origin`` and the ``shift`` from it, the prompt ``rel`` relative to
    it, the alignment ``found`` and the demo → relative-prompt similarity ``T_rel``, the pace
    ``rate`` the rollout is retimed by (None: not retimed), the step ``guard``, the caller's
    ``max_steps``, and :meth:`GeoGP._completed_lane`'s ``head``, ``lane`` and ``reason``."""

    origin: np.ndarray
    shift: Similarity
    rel: np.ndarray
    found: object
    T_rel: Similarity
    rate: float | None
    guard: int
    max_steps: int | None
    head: tuple
    lane: RolloutLane | None
    reason: str | None


class GeoGP:
    """Geometry-invariant one-shot GP skill model.

    >>> from p2a.datasets.demos import load_demo
    >>> from p2a.geometry import Similarity
    >>> demo = load_demo("alpha")                       # (T, 2) metres at 20 Hz
    >>> model = GeoGP(alignment="procrustes").fit(demo)
    >>> moved = Similarity(1.5, 0.7, [0.3, -0.1]).apply(demo[:len(demo) // 2])
    >>> pred = model.predict(moved)                     # the rest, in the prompt's frame
    >>> pred.positions.shape[1], pred.std.shape[1], pred.stop_reason in ("converged", "max_steps")
    (2, 3, True)

    Every prediction says whether the prompt fits the skill (``pred.fits``, ``pred.misfit``,
    :meth:`fit_verdict`): a mirrored drawing (taught y-down on a tablet, prompted y-up) or
    another shape is flagged. ``GeoGP(reflections=True)`` aligns mirrored prompts too and
    completes them as it completes unmirrored ones:

    >>> mirrored = moved * [1, -1]
    >>> model.predict(mirrored).fits, GeoGP(reflections=True).fit(demo).predict(mirrored).fits
    (False, True)
    """

    def __init__(self, config=None, **fields_):
        self.config = config_from(config, **fields_)
        c = self.config
        spec = plain(c.alignment)
        spec = {"name": spec} if isinstance(spec, str) else spec
        if isinstance(spec, dict) and spec.get("name") == "paper":
            spec = {"heading_samples": c.heading_samples, **spec}  # the model's heading count
        self.alignment = make_alignment(spec)
        if c.reflections:   # mirrored fits too, for predictions and a library's classification
            self.alignment = ReflectingAlignment(self.alignment)
        self.calibration = load_calibration(plain(c.calibration))
        self.demo: np.ndarray | None = None
        self.others: list[GeoGP] = []     # one-rendition models of renditions 2..K (few-shot)
        self.stroke_skills: list = []     # a skill of several strokes: one StrokeSkill a rendition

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
        """The fewest prompt samples :meth:`predict` accepts: 3, the shortest prefix Procrustes
        matches (heading_samples + 1 for an alignment that reads the prompt's start heading,
        the paper's), or ``config.min_prompt`` where that is higher. A prompt shorter than the
        window is completed from the demonstration (:meth:`_completed_lane`), so the window
        sets no floor."""
        strategy = getattr(self.alignment, "base", self.alignment)     # a ReflectingAlignment's own
        heading = self.config.heading_samples + 1 if hasattr(strategy, "heading_samples") else 3
        return max(self.config.min_prompt or 3, heading, 3)

    @property
    def _retime_floor(self) -> int:
        """The matched length from which a prompt that fills the window is retimed: the floor
        that was :attr:`min_prompt` before short prompts were completed (``config.min_prompt``
        or the window, at least heading_samples + 1 and 3), so those prompts' predictions are
        unchanged."""
        return max(self.config.min_prompt or self.config.window, self.config.heading_samples + 1, 3)

    def fit(self, demo) -> GeoGP:
        """Learn from one demonstration ``demo`` (T, d), d = 2 or 3, or from a list of K
        renditions of one skill (each (T_k, d), any lengths, placements, scales and
        rotations, all of one d): rendition 1 is fitted as a single demonstration is, and each
        further one gets a one-rendition model of its own (:attr:`others`; :meth:`predict`
        combines them, :mod:`p2a.model.renditions`). Returns ``self``; on bad input raises
        ``ValueError`` (naming the rendition) and leaves the model as it was."""
        renditions = split_renditions(demo)
        if any(isinstance(r, Drawing) and r.n_strokes > 1 for r in renditions):
            return self._build_drawings(renditions, [None] * len(renditions))
        renditions = [r.strokes[0] if isinstance(r, Drawing) else r for r in renditions]
        return self._build(renditions, [None] * len(renditions))

    def _build_drawings(self, drawings: list, raw_states: list) -> GeoGP:
        """:meth:`fit` of renditions of which one at least has several strokes: a
        :class:`~p2a.model.strokes.StrokeSkill` each, every stroke long enough for the GP's
        windows fitted as a one-stroke skill (raw state None) or restored (its raw state in
        ``raw_states[k]``, a list per stroke); shorter strokes are replayed."""
        from p2a.model.strokes import StrokeSkill

        skills = []
        for k, (d, states) in enumerate(zip(drawings, raw_states)):
            name = "demonstration" if len(drawings) == 1 else f"rendition {k + 1}"
            d = as_drawing(d, name, dim=skills[0].drawing.dim if skills else None)
            states = [None] * d.n_strokes if states is None else list(states)
            if len(states) != d.n_strokes:
                raise ValueError(f"{name}: {d.n_strokes} strokes but {len(states)} stored GP states")
            models = [GeoGP(self.config)._fit_one(s, st) if self._fits_stroke(s) else None
                      for s, st in zip(d.strokes, states)]
            skills.append(StrokeSkill(d, models, self))
        self.stroke_skills, self.others = skills, []
        self.demo = skills[0].drawing.points
        return self

    def _fits_stroke(self, stroke: np.ndarray) -> bool:
        """Whether a stroke of a drawing gets a GeoGP of its own (else it is replayed)."""
        return len(stroke) >= self.min_demo and float(np.ptp(stroke, axis=0).max()) > 0

    def _restore(self, demos, gp_state: dict, other_states=()) -> GeoGP:
        """What :meth:`fit` builds from the renditions ``demos`` (rendition 1 first), with
        each GP restored bit for bit from its stored raw state instead of trained:
        ``gp_state`` rendition 1's, ``other_states`` those of renditions 2..K
        (:meth:`state`'s; :meth:`from_state`). Returns ``self``; ``ValueError`` on bad input."""
        states = [gp_state, *other_states]
        if len(states) != len(demos):
            raise ValueError(f"{len(demos)} renditions but {len(states)} stored GP states")
        return self._build(list(demos), states)

    def _build(self, renditions: list, raw_states: list) -> GeoGP:
        """:meth:`fit` of the renditions (a list of K ≥ 1), each rendition's GP trained
        (raw state None) or restored from the raw state at its index in ``raw_states``."""
        if len(renditions) > 1:
            from p2a.model.renditions import check_renditions

            checked = check_renditions(renditions, self.min_demo)
            others = [GeoGP(self.config)._fit_one(r, s) for r, s in zip(checked[1:], raw_states[1:])]
            self._fit_one(checked[0], raw_states[0])
            self.others = others
            return self
        self._fit_one(renditions[0], raw_states[0])
        self.others = []
        return self

    def _fit_one(self, demo, raw_state: dict | None = None) -> GeoGP:
        """Fit one rendition ``demo``; its GP trained, or restored from ``raw_state``
        (:meth:`GPModelSet.fit <p2a.gp.model_set.GPModelSet.fit>`)."""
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
                        c.standardise_targets, c.ard, c.local_experts).fit(X, Y, raw_state=raw_state)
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
            raise ValueError(f"prompt too short: {counted(len(prompt), 'sample')}, the model needs "
                             f"at least {self.min_prompt}")
        require_moving(prompt, "prompt")
        return prompt

    def align(self, prompt):
        """The alignment strategy's result for ``prompt`` (validated)."""
        self._require_fit()
        return self.alignment.align(self.demo, self.check_prompt(prompt))

    def learn(self, demo) -> GeoGP:
        """Add one rendition ``demo`` (T, d) of the skill, keeping the fitted ones; returns
        ``self``. ``ValueError`` naming the rendition (and the model as it was) on bad input.

        >>> from p2a.datasets.demos import load_demo
        >>> model = GeoGP().fit(load_demo("s")).learn(1.2 * load_demo("s")[::2])
        >>> len(model.renditions)
        2
        """
        from p2a.model.renditions import check_renditions

        self._require_fit()
        if self.stroke_skills or isinstance(demo, Drawing) and demo.n_strokes > 1:
            from p2a.model.strokes import skills_of

            fresh = GeoGP(self.config)._build_drawings([as_drawing(demo, "rendition", self.dim)], [None])
            self.stroke_skills = skills_of(self) + fresh.stroke_skills   # the fitted ones kept
            self.others = []
            return self
        if isinstance(demo, Drawing):
            demo = demo.strokes[0]
        checked = check_renditions(self.renditions + [demo], self.min_demo)
        self.others = self.others + [GeoGP(self.config).fit(checked[-1])]   # a new list: copies keep theirs
        return self

    @property
    def renditions(self) -> list:
        """The demonstrations the skill was learned from (K ≥ 1), rendition 1 first: arrays
        (T_k, d), or :class:`~p2a.drawing.Drawing` for a skill of several strokes."""
        self._require_fit()
        if self.stroke_skills:
            return [s.drawing for s in self.stroke_skills]
        return [self.demo] + [m.demo for m in self.others]

    def predict(self, prompt, max_steps: int | None = None, stop: bool = True, *,
                alignment=None) -> Prediction:
        """The rest of the skill from ``prompt`` (k, d), in the prompt's frame; with several
        renditions, every rendition's continuation weighed by how well it explains the prompt
        (:func:`p2a.model.renditions.combine`; each rendition aligns on its own, or reuses
        its entry of an ``alignment`` list given, one :class:`~p2a.alignment.base.Alignment`
        a rendition, as :meth:`SkillLibrary.complete` passes its classification's; one
        rendition reuses one alignment; a drawing a :class:`~p2a.model.strokes.StrokeMatch`
        of :meth:`match_drawing`). See :meth:`predict_one` for the rollout."""
        if isinstance(prompt, Drawing) and not self.stroke_skills and prompt.n_strokes == 1 \
                and not prompt.lifted:
            prompt = prompt.strokes[0]    # a one-stroke prompt of a one-stroke skill: as an array
        if self.stroke_skills or isinstance(prompt, Drawing):
            from p2a.model.strokes import predict_drawing

            return predict_drawing(self, self.check_drawing(prompt), max_steps, stop, alignment)
        if self.others:
            if alignment is not None and not (isinstance(alignment, (list, tuple))
                                              and len(alignment) == len(self.others) + 1):
                raise ValueError(f"a skill of {len(self.others) + 1} renditions reuses a list of as "
                                 f"many alignments, one a rendition; got {type(alignment).__name__}")
            return self._predict_renditions(prompt, max_steps, stop, alignment)
        return self.predict_one(prompt, max_steps, stop, alignment=alignment)

    def check_drawing(self, prompt) -> Drawing:
        """Validate a prompt drawing (a :class:`~p2a.drawing.Drawing`, or one array: one
        stroke) of the model's d: a prompt still inside its first stroke needs
        :attr:`min_prompt` samples, as a one-stroke prompt does, and the ink must move."""
        self._require_fit()
        prompt = as_drawing(prompt, "prompt", dim=self.dim)
        if prompt.n_strokes == 1 and not prompt.lifted:
            self.check_prompt(prompt.strokes[0])
        elif prompt.arc_length <= 1e-9 * max(1.0, float(np.abs(prompt.points).max())):
            raise ValueError(f"prompt does not move (inked length {prompt.arc_length:.3g})")
        return prompt

    def match_drawing(self, prompt) -> list:
        """Where the prompt drawing lies on each rendition of the skill
        (:class:`~p2a.model.strokes.StrokeMatch`, one per rendition); a one-stroke skill is
        a drawing of one stroke here."""
        from p2a.model.strokes import skills_of

        prompt = self.check_drawing(prompt)
        return [s.match(prompt) for s in skills_of(self)]

    def _predict_renditions(self, prompt, max_steps, stop, alignments=None) -> Prediction:
        """:meth:`predict` of several renditions: each aligned first, as :meth:`predict_one`
        would (relative to the prompt's first sample; ``alignments``: one a rendition, of the
        prompt itself, found already), and only those whose weight can count in
        :func:`~p2a.model.renditions.combine` (above its ``KEEP_WEIGHT``, and the best) rolled
        out, all at once (:func:`~p2a.model.batched.roll_out`): the others' rollouts it would
        drop."""
        from p2a.model.renditions import (
            KEEP_WEIGHT,
            combine,
            expected_steps,
            rendition_calibration,
            rendition_weights,
            rollout_caps,
            tempo_misfit,
        )

        self._require_fit()
        prompt = self.check_prompt(prompt)
        if max_steps is not None:
            max_steps = positive_int(max_steps, "max_steps")
        models = [self] + self.others
        rel = prompt - prompt[0]
        found = ([m.alignment.align(m.demo, rel) for m in models] if alignments is None
                 else list(alignments))
        spec = self.config.renditions
        tempo = [tempo_misfit(rel, m.demo[a.matched_start:a.matched_start + a.matched_length])
                 for m, a in zip(models, found)]
        ranked = [a.score + spec["tempo_weight"] * t for a, t in zip(found, tempo)]
        w = rendition_weights(ranked, spec["temperature"])
        best = int(np.argmax(w))
        expected = expected_steps([len(m.demo) - a.matched_start - a.matched_length
                                   for m, a in zip(models, found)],
                                  [m._pace(a, len(prompt)) for m, a in zip(models, found)])
        caps = [None] * len(models) if max_steps is None else rollout_caps(max_steps, expected, w)
        kept = [k for k in range(len(models)) if w[k] > KEEP_WEIGHT or k == best]
        # found here: aligned relative to the prompt's first sample; given: with the prompt itself
        plans = {k: models[k]._plan(prompt, caps[k], stop, None if alignments is None else found[k],
                                    found[k] if alignments is None else None) for k in kept}
        lanes = [plans[k].lane for k in kept if plans[k].lane is not None]
        rolled = iter(roll_out(lanes))
        preds = [models[k]._predicted(plans[k], next(rolled) if plans[k].lane else None, k == best)
                 if k in plans else None for k in range(len(models))]
        pred = combine(preds, prompt, spec["temperature"],
                       rendition_calibration(spec["calibration"], len(preds)),
                       scores=ranked, expected=expected, max_steps=max_steps)
        pred.info["tempo_misfits"] = tempo
        return pred

    def _retimed(self, found, k: int) -> bool:
        """Whether a k-sample prompt aligned as ``found`` is retimed: with ``retime``, when its
        matched prefix holds at least :attr:`_retime_floor` samples, or when the prompt is
        shorter than the window (its history is then completed with demo samples, at the
        demo's pace, :meth:`_completed_lane`: the prompt must be at that pace too)."""
        c = self.config
        return c.retime and (found.matched_length >= self._retime_floor or k < c.window)

    def _pace(self, found, k: int) -> float:
        """Prompt samples per demo sample for a k-sample prompt aligned as ``found``: k/L
        when retimed (:meth:`_retimed`, a matched prefix of L samples), else 1."""
        return k / found.matched_length if self._retimed(found, k) else 1.0

    def predict_one(self, prompt, max_steps: int | None = None, stop: bool = True, *,
                    alignment=None, _relative=None, _verdict: bool = True) -> Prediction:
        """Predict the rest of the skill from ``prompt`` (k, d), in the prompt's frame.

        Rolls out until the stopping rule fires (``stop=True``): E_σ ≥ √3 σn and E_d ≤ δ_d,
        E_σ the norm of the 1 + d predictive std (a floor: it never falls below σn), E_d the
        distance to the demo's final point mapped into the prompt frame, δ_d = stop_tolerance
        × (scale × the demo's largest radius); armed once the path has been more than 2 δ_d
        from the end point (closed shapes). With ``stop_at_closest`` it stops at the closest
        approach inside the δ_d ball (the paper: on entering it); with ``land_on_end`` a
        converged prediction then ends on the end point by a straight approach.
        ``max_steps`` caps the number of predicted samples; without it the rollout is
        guarded at max_steps_factor × demo length (demo-pace steps).
        With ``retime`` a prompt drawn faster or slower than the demo (k prompt samples
        matched to L demo samples) is resampled to L samples at the demo prefix's arc-length
        fractions before the rollout, so the GP's windows see the demo's pace, and the
        prediction is resampled back to the prompt's pace (k/L samples per demo sample).
        ``alignment`` reuses an :class:`~p2a.alignment.base.Alignment` already found for this
        prompt (as :meth:`SkillLibrary.complete` does after classifying).
        A prompt of at least :attr:`min_prompt` (3) samples but shorter than the window — after
        retiming, fewer than w samples at the demo's pace — is completed with the
        demonstration's own next samples (:meth:`_completed_lane`); they are the first
        predicted samples (``info["completed"]`` of them, at the prompt's pace like the rest).
        With ``denoise`` a prompt whose sample noise (beyond the matched demo prefix's own
        roughness, :func:`prompt_noise`) exceeds a fraction of its step is smoothed
        (Savitzky–Golay) before the rollout; exact and clean prompts are used as they are.
        Whether the prompt fits (:attr:`Prediction.fits`, :meth:`fit_verdict`) is judged from
        the alignment alone. With ``reflections`` the alignment may be mirrored
        (``transform.reflection``, ``info["reflected"]``); the rollout is the same.
        """
        plan = self._plan(prompt, max_steps, stop, alignment, _relative)
        return self._predicted(plan, roll_out([plan.lane])[0] if plan.lane else None, _verdict)

    def _plan(self, prompt, max_steps, stop: bool, alignment, relative) -> _Plan:
        """What :meth:`predict_one` does before its rollout: the prompt checked, aligned
        (or by the ``alignment`` given; ``relative``: the alignment with the prompt relative
        to its first sample, found already), mapped into the demo frame, and its rollout laid
        out (:meth:`_completed_lane`)."""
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
        found, T_rel, local, retimed = self._in_demo_frame(rel, shift, alignment, relative)
        rate = self._pace(found, len(prompt))
        steps = guard if max_steps is None else int(np.ceil(max_steps / rate))
        head, lane, reason = self._completed_lane(local, found, T_rel, steps, stop,
                                                  guarded=max_steps is None)
        return _Plan(origin, shift, rel, found, T_rel, rate if retimed else None, guard, max_steps,
                     head, lane, reason)

    def _predicted(self, plan: _Plan, rollout, verdict: bool) -> Prediction:
        """The prediction of a :meth:`_plan` whose lane (if any) rolled out as ``rollout``
        (:func:`~p2a.model.batched.roll_out`'s tuple): back at the prompt's pace, landed,
        in the prompt's frame, with its ``info`` and tube inputs (``verdict``: with
        :meth:`fit_verdict`)."""
        found, T_rel, max_steps = plan.found, plan.T_rel, plan.max_steps
        positions, stds, pos_var = plan.head
        reason, completed = plan.reason, len(positions)
        if rollout is not None:
            positions, stds, pos_var = (np.concatenate([a, b]) for a, b in zip(plan.head, rollout[:3]))
            reason = rollout[3]
        positions, stds, pos_var, reason = self._at_prompt_pace(
            (positions, stds, pos_var), reason, plan.rel[-1], plan.rate,
            plan.guard if max_steps is None else max_steps, max_steps is not None,
            T_rel.apply(self.demo[-1]))
        T = plan.shift.compose(T_rel)
        delta_d, delta_sigma = self._thresholds(T)
        info = dict(found.info)
        info.update(residual=found.residual, score=found.score, matched_length=found.matched_length,
                    matched_start=found.matched_start, pace=self._pace(found, len(plan.rel)),
                    completed=completed, delta_d=delta_d, delta_sigma=delta_sigma,
                    calibration=self.calibration.name)
        if verdict:
            info.update(self.fit_verdict(plan.rel, found))
        inputs = TubeInputs.build(plan.rel, positions, found.residual, np.sqrt(np.cumsum(pos_var)))
        return Prediction(positions + plan.origin, stds, reason, T, info, inputs, self.calibration)

    def fit_verdict(self, prompt, found) -> dict:
        """Whether ``prompt`` (k, d), aligned as ``found``, fits the skill: the ``info`` entries
        of its prediction that :attr:`Prediction.fits` reads. ``fits`` is False where its
        misfit m (``found.residual``, the mean distance of corresponding points over the
        prompt's path length) exceeds ``misfit_threshold``, or — with ``mirror_check`` and
        without ``reflections`` — where m exceeds its ``floor`` and is more than ``ratio``
        times the misfit of the prompt mirrored (:func:`~p2a.alignment.procrustes.mirror`;
        ``mirror_misfit``, aligned only when m exceeds the floor): a prompt that the
        skill's mirror image explains far better. Returns ``{"fits", "misfit_threshold"}``,
        ``"mirror_misfit"`` where it was aligned and a one-line ``"misfit_note"`` where the
        prompt does not fit."""
        c, m = self.config, float(found.residual)
        out = {"misfit_threshold": c.misfit_threshold}
        check = None if c.reflections else c.mirror_check
        if check is not None and m > check["floor"]:
            flipped = mirror(prompt.shape[1]).apply(prompt - prompt[0])
            out["mirror_misfit"] = float(self.alignment.align(self.demo, flipped).residual)
        note = misfit_note(m, c.misfit_threshold, out.get("mirror_misfit"), check)
        out["fits"] = note is None
        if note is not None:
            out["misfit_note"] = note
        return out

    def _in_demo_frame(self, rel: np.ndarray, shift: Similarity, alignment, relative=None):
        """The prompt (relative to its first sample, ``shift`` undoing that) aligned with the
        demo (or by the ``alignment`` given), mapped into the demo's frame, denoised and —
        with ``retime`` — resampled like the matched demo segment. Returns the alignment,
        the demo → relative-prompt similarity, the local prompt and whether it was retimed.
        ``relative``: the demo's alignment with ``rel`` itself, found already."""
        c = self.config
        if alignment is None:
            found = self.alignment.align(self.demo, rel) if relative is None else relative
            T_rel = found.transform
        else:
            found = alignment
            T_rel = shift.inverse().compose(found.transform)
        local = T_rel.inverse().apply(rel)
        L, a0 = found.matched_length, found.matched_start
        local, _ = denoise(local, self.demo[a0:a0 + max(L, 3)], c.denoise)
        retimed = self._retimed(found, len(rel))
        if retimed:  # also when k == L: the windows are sensitive to the sampling phase
            local = resample_like(local, self.demo[a0:a0 + L])
        return found, T_rel, local, retimed

    def _completed_lane(self, local: np.ndarray, found, T_rel, steps: int, stop: bool,
                        guarded: bool):
        """The rollout from the prompt in the demo frame, ``local`` (n, d), for at most
        ``steps`` demo-pace samples, laid out: ``(head, lane, reason)``, the ``head``
        (positions, stds, pos_var) that comes before the rollout, the
        :class:`~p2a.model.batched.RolloutLane` to roll out (None: none, the head is all) and,
        without a lane, the head's stop reason.

        The GP's windows need w samples. A prompt with fewer (a short prompt: the alignment
        still matches it, by Procrustes, to a demo prefix of L ≥ 3 samples, and with
        ``retime`` it is resampled to them) has its history completed by the demonstration's
        own next w − n samples after that prefix, mapped into the prompt's frame by the
        similarity found. Those are what the alignment says comes next, and what the GP was
        trained on, so its first window is one of the demo's own (the prompt's part aside) and
        the rollout goes on from there as usual. The completed samples are the head: the
        prediction's first; like a replay's they carry no GP spread (std 0; the tube reads
        their misfit and horizon). Such a history is the demonstration's in all but the
        prompt, so the end test is armed where the demo's path up to it has been
        (:meth:`_demo_armed`): a short prompt matched to a segment near the end point is not
        rolled past it. A demonstration that ends within those samples is replayed to its end,
        converged. A history of w samples or more is rolled out as it is (an empty head)."""
        w = self.config.window
        end = found.matched_start + found.matched_length   # the demo sample after the match
        need = max(w - len(local), 0)
        lead = self.demo[end:end + need]
        phase = end + len(lead) - w     # the training window that the history's last ends
        # one sample at a time, as the end point is mapped: a rest that ends there lands on it
        moved = np.array([T_rel.apply(p) for p in lead]).reshape(len(lead), self.dim)
        head = (moved, np.zeros((len(lead), self.layout.n_xi)), np.zeros(len(lead)))
        if need and (len(lead) < need or steps <= len(lead)):  # the demo's rest, or the cap, first
            n = min(steps, len(lead))
            reason = "converged" if len(lead) < need and n == len(lead) else "max_steps"
            return tuple(a[:n] for a in head), None, reason
        hist = self.frame.encode(np.vstack([local, lead]))
        armed = bool(need) and self._demo_armed(end + len(lead))
        return head, RolloutLane(self, hist, T_rel, steps - len(lead), stop, guarded, phase, armed), None

    def _demo_armed(self, n: int) -> bool:
        """Whether the demo's first ``n`` samples have been more than 2 δ_d from its end point
        (δ_d in demo units): the arming of :class:`~p2a.model.rollout.EndTest`, read on the demo."""
        reach = 2 * self.config.stop_tolerance * self.frame.r_max
        return bool(np.any(np.linalg.norm(self.demo[:n] - self.demo[-1], axis=1) > reach))

    def _at_prompt_pace(self, rollout, reason: str, last, rate, cap: int, capped: bool, end):
        """The rollout's (positions, stds, pos_var) resampled back to the prompt's pace (``rate``
        k/L; None: not retimed), cut to the caller's ``cap`` when ``capped``, and — converged,
        with ``land_on_end`` — finished on the ``end`` point within ``cap`` samples."""
        positions, stds, pos_var = rollout
        if rate is not None:
            positions, stds, pos_var = retime(last, positions, stds, pos_var, rate)
        if capped and len(positions) > cap:  # retiming overshot the cap
            positions, stds, pos_var = positions[:cap], stds[:cap], pos_var[:cap]
            reason = "max_steps"
        if self.config.land_on_end and reason == "converged" and len(positions):
            positions, stds, pos_var = land(last, positions, stds, pos_var, end,
                                             cap - len(positions))
        return positions, stds, pos_var, reason

    def _thresholds(self, T) -> tuple[float, float]:
        """δ_d (prompt units) and δ_σ = √3 σn (the GP's units) for the similarity ``T``."""
        return (self.config.stop_tolerance * T.scale * self.frame.r_max,
                float(np.sqrt(3 * self.gp.noise_variance.mean())))

    def _rollout(self, hist: np.ndarray, T, max_steps: int, stop: bool, guarded: bool = False,
                 phase: int | None = None, armed: bool = False):
        """Roll the features forward from ``hist`` (k, 1 + d), this rendition alone: one
        :class:`~p2a.model.batched.RolloutLane` through :func:`~p2a.model.batched.roll_out`
        (each step decoded for the stopping rule; the variances of all the steps' inputs
        computed at once afterwards). ``phase``: the training window the alignment matched the
        prompt's end to (local experts start there). ``armed``: the end test is armed from the
        start (else by the history's own path)."""
        return roll_out([RolloutLane(self, hist, T, max_steps, stop, guarded, phase, armed)])[0]

    # ------------------------------------------------------------------ checkpoints
    def state(self) -> dict:
        """Checkpoint payload (plain containers and tensors only)."""
        self._require_fit()
        if self.stroke_skills:
            from p2a.model.strokes import drawings_state

            return {"config": checkpoint.plain_config(asdict(self.config)),
                    "demo": checkpoint.to_tensor(self.demo),
                    "drawings": drawings_state(self.stroke_skills)}
        state = {"config": checkpoint.plain_config(asdict(self.config)),
                 "demo": checkpoint.to_tensor(self.demo),
                 "gp": self.gp.raw_state()}
        if self.others:   # a checkpoint of one rendition has no such key (and older ones neither)
            state["renditions"] = [{"demo": checkpoint.to_tensor(m.demo), "gp": m.gp.raw_state()}
                                   for m in self.others]
        return state

    @classmethod
    def from_state(cls, state: dict) -> GeoGP:
        """The model :meth:`state` saved: what :meth:`fit` built from its renditions, each GP's
        trained hyperparameters restored (not retrained), so it predicts bit for bit as the
        saved model did. ``ValueError`` for a payload that holds no valid GeoGP state."""
        try:
            model = cls(config_of_state(state["config"]))
            if "drawings" in state:
                from p2a.model.strokes import drawings_of_state

                return model._build_drawings(*drawings_of_state(state["drawings"]))
            others = list(state.get("renditions", []))
            demos = [checkpoint.to_numpy(state["demo"])] + [checkpoint.to_numpy(o["demo"]) for o in others]
            return model._restore(demos, dict(state["gp"]), [dict(o["gp"]) for o in others])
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
        if self.stroke_skills:
            n = self.stroke_skills[0].n_strokes
            state = (f"fitted on a drawing of {n} strokes" if len(self.stroke_skills) == 1 else
                     f"fitted on {len(self.stroke_skills)} renditions of drawings")
        elif self.fitted and self.others:
            state = f"fitted on {len(self.others) + 1} renditions"
        return f"GeoGP({state}, alignment={self.alignment.name!r}, window={self.config.window})"
def misfit_note(misfit: float, threshold: float | None, mirror_misfit: float | None,
                check: dict | None) -> str | None:
    """Why a prompt of ``misfit`` does not fit its skill (:meth:`GeoGP.fit_verdict`), one
    line, or None where it fits: its mirror image fits ``check["ratio"]`` times better
    (``mirror_misfit``, None where not aligned), or it exceeds ``threshold`` (None: never).

    >>> misfit_note(0.01, 0.06, None, None) is None
    True
    >>> misfit_note(0.11, 0.06, None, None)[:34]
    'the prompt does not fit the skill:'
    """
    if check is not None and mirror_misfit is not None and misfit > check["ratio"] * mirror_misfit:
        return (f"the prompt fits the skill mirrored: misfit {misfit:.3g} is over {check['ratio']:g}x "
                f"its mirror image's {mirror_misfit:.3g} (GeoGP(reflections=True) allows mirrored prompts)")
    if threshold is not None and misfit > threshold:
        return (f"the prompt does not fit the skill: misfit {misfit:.3g} > misfit_threshold "
                f"{threshold:g} (another shape, or drawn differently?)")
    return None


def split_renditions(demo) -> list:
    """``demo`` as a list of renditions: a list or tuple of (T, d) arrays or drawings stays a
    list, one array (or nested list of points) or drawing becomes a list of one;
    ``ValueError`` for an empty list."""
    if isinstance(demo, Drawing):
        return [demo]
    if isinstance(demo, (list, tuple)) and len(demo) and all(
            isinstance(r, Drawing) or np.ndim(r) == 2 or hasattr(r, "detach") and r.dim() == 2
            for r in demo):
        return list(demo)
    if isinstance(demo, (list, tuple)) and not len(demo):
        raise ValueError("no demonstration: the list of renditions is empty")
    return [demo]
