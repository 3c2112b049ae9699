"""SkillLibrary: many one-shot skills, classification of a prompt, completion.

Each skill is a :class:`~p2a.model.geogp.GeoGP` fitted on one demonstration — or any
:class:`~p2a.predictors.base.Predictor` the library is told to build (``model=``: a
``_target_`` node, a class or factory, or an unfitted instance to copy). The paper's score
e_i = Σ_j ‖p(t_j) − p_i(t_j)‖ compares the prompt with skill i's demonstration mapped onto it
by the alignment found; here it is made scale-free — the mean distance of corresponding points
divided by the prompt's path length — so a prompt drawn twice as large scores the same.
``probabilities`` are a softmax over −e_i/τ; ``ambiguous`` is set when the best two scores
are closer than ``ambiguity_margin`` (a short, still featureless prompt fits many skills),
unless the best skill has several renditions and either the runner-up scores at least
``rendition_ratio`` (1.8) times its score — its best rendition explains the prompt clearly
better than anything else does — or, with ``second_rendition=True`` (off by default), its
second-best rendition also scores below the runner-up: two of its renditions explain the
prompt better than anything else does, however close the best scores are. With
``rendition_ambiguity_margin`` (None by default), that margin replaces ``ambiguity_margin``
where the best skill has several renditions; a best skill of one rendition keeps
``ambiguity_margin``. Both options commit more prompts of known shapes, and also more of
absent ones whose start resembles a skill's (docs/few_shot.md), so they are opt-in.

Recognition uses the alignment's full rotation invariance by default. With ``rotation_prior``
w a skill's score also counts w (1 − cos θ), θ the rotation that maps its demonstration onto
the prompt: for skills people draw upright (letters), where a "u" turned over is an "n";
the completion still follows the alignment found.

A shape that is not in the library is not silently completed as a known skill: by default
the bundled open-set rule (``open_set="default"``, :mod:`p2a.skills.open_set`) marks a prompt
``unknown`` when even its best skill fits too poorly for how much of that skill it covers,
and a skill of several renditions must also accept it by its own
:class:`~p2a.skills.open_set.RenditionRule`. ``classify`` then returns ``unknown=True`` and
``skill=None`` (``best`` still names the best fit, ``scores`` and ``probabilities`` are
as without the rule) and ``complete`` raises :class:`UnknownPrompt` (a ``ValueError``).
``open_set=None`` turns both rules off: every prompt is then some skill. The rule only
gates: a prompt it accepts is scored, classified and completed exactly as without it.

A library of more than ``index["above"]`` skills first asks its signature index
(:class:`p2a.skills.index.SignatureIndex`) for the ``index["candidates"]`` skills whose
prefixes (of any of their renditions) fit the prompt best — with the library's alignment's
tempo prior, where it has one (:class:`p2a.skills.index.TempoPrior`), as that alignment would
score them — and aligns only those; ``scores`` and ``probabilities`` then hold those
candidates (``index``: ``above`` 64, ``candidates`` 32, ``points`` 16, ``prefixes`` 40).
There, where the best skill has several renditions, ``index["margin"]`` (0.0005; None: the
margins above) replaces the ambiguity margin: among many skills of one rendition each, the
prompt's own skill of several renditions is often within 0.003 of a look-alike's best prefix
yet still the better fit (chosen on the dev half's commits among 1000 skills,
docs/few_shot.md). A library of at most ``index["above"]`` skills is not affected. The
index signs planar curves; a library of 3-D skills (all skills of a library share one
dimension) aligns every skill.

A skill is aligned with the prompt on the demonstrations the library handed it (or its
``renditions``, where it has them) by an alignment strategy: the library's ``alignment``
if one is given, else the predictor's own ``alignment`` attribute (GeoGP's, the replay's),
else Procrustes alignment with its defaults. So any predictor can be classified; one that
aligns with its own strategy and whose ``predict`` takes ``alignment=`` (GeoGP) is handed
the alignment found, so a completion does not align twice.
"""

from __future__ import annotations

import copy
import inspect
from dataclasses import asdict, dataclass, field

import numpy as np

from p2a import checkpoint
from p2a.alignment.base import AlignmentStrategy, make_alignment
from p2a.config import plain
from p2a.drawing import Drawing
from p2a.geometry.paths import arc_length
from p2a.model.geogp import GeoGP
from p2a.model.presets import GeoGPConfig, config_from, config_of_state
from p2a.prediction import Prediction
from p2a.predictors.base import GEOGP_TARGETS, Predictor, as_renditions, check_predictor
from p2a.skills.index import SignatureIndex, TempoPrior
from p2a.skills.open_set import RenditionRule, load_open_set
from p2a.validation import as_trajectory, positive, positive_int, require_moving


class UnknownPrompt(ValueError):
    """``SkillLibrary.complete`` of a prompt the open-set rule finds no skill for;
    ``classification`` is the library's :class:`Classification` of it (``unknown``)."""

    def __init__(self, message: str, classification=None):
        super().__init__(message)
        self.classification = classification


@dataclass
class Classification:
    """Which skill a prompt is: ``skill`` (the best-fitting name; None when ``unknown``),
    ``scores`` {name: e_i} (lower is better), ``probabilities`` {name: p} (how the skills of
    the library share the prompt between them, summing to 1: *not* the probability that the
    prompt is any of them — an ``unknown`` prompt still has a most probable skill), ``ambiguous``
    (the best two are too close to tell apart), ``unknown`` (with an open-set rule: not even
    the best fits well enough, :mod:`p2a.skills.open_set`), ``best`` (the best-fitting name, known
    or not), ``matched_fraction`` (how much of ``best``'s best-fitting rendition the prompt
    covers: its alignment's matched end over that rendition's length, what the open-set rule
    reads), ``rendition_scores`` {name: every rendition's score, best first} and
    :attr:`committed`."""

    skill: str | None
    scores: dict[str, float]
    probabilities: dict[str, float]
    ambiguous: bool
    alignments: dict = field(default_factory=dict, compare=False, repr=False)
    unknown: bool = False
    best: str | None = None
    matched_fraction: float = float("nan")
    rendition_scores: dict = field(default_factory=dict, compare=False, repr=False)
    rendition_alignments: dict = field(default_factory=dict, compare=False, repr=False)

    def alignment_for(self, name: str):
        """What ``GeoGP.predict(prompt, alignment=...)`` of skill ``name`` reuses from this
        classification: the list of its renditions' alignments (rendition 1 first; without the
        rotation prior's score term) where it has several, else its alignment (None where
        ``name`` was not aligned)."""
        several = self.rendition_alignments.get(name, [])
        return list(several) if len(several) > 1 else self.alignments.get(name)

    @property
    def committed(self) -> bool:
        """A skill was chosen, and the prompt is neither ambiguous nor unknown."""
        return self.skill is not None and not self.ambiguous and not self.unknown


class SkillLibrary:
    """A named set of one-shot skills: GeoGP models (``model``: a preset name or GeoGP fields,
    default ``"default"``) or any other :class:`~p2a.predictors.base.Predictor` (``model``: a
    ``{"_target_": "pkg.Class", **kwargs}`` node, a class or zero-argument factory, or an
    unfitted instance, copied for each skill). ``alignment`` (a name or ``{name, ...}``)
    classifies the skills of a predictor that has no ``alignment`` of its own (default:
    ``"procrustes"``); GeoGP skills take theirs from the model config.

    ``open_set``: the open-set rule (see the module): a bundled name (default ``"default"``,
    ``p2a/_open_set/default.json``), an :class:`~p2a.skills.open_set.OpenSetRule` or its
    dict, or None (off: every prompt is some skill). A checkpoint keeps the rule it was
    saved with, None included; one saved before the rule existed (no ``open_set`` in its
    config) loads with the default rule.

    >>> from p2a.datasets.demos import load_demo
    >>> lib = SkillLibrary()
    >>> lib.add("alpha", load_demo("alpha")); lib.add("s", load_demo("s"))
    >>> c = lib.classify(2.0 * load_demo("s")[:90] + 0.1)
    >>> c.skill, c.ambiguous
    ('s', False)
    >>> skill, pred = lib.complete(2.0 * load_demo("s")[:90] + 0.1)
    >>> skill, pred.positions.shape[1]
    ('s', 2)
    >>> from p2a.predictors import ProcrustesReplay
    >>> peers = SkillLibrary(model=ProcrustesReplay)
    >>> peers.add("alpha", load_demo("alpha")); peers.add("s", load_demo("s"))
    >>> skill, pred = peers.complete(2.0 * load_demo("s")[:90] + 0.1)
    >>> skill, type(peers["s"]).__name__
    ('s', 'ProcrustesReplay')
    >>> heart = 1.5 * load_demo("heart")[:150] + 0.1     # a shape the library does not hold
    >>> c = lib.classify(heart)
    >>> c.unknown, c.skill, c.best
    (True, None, 's')
    >>> lib.complete(heart)
    Traceback (most recent call last):
    ...
    p2a.skills.library.UnknownPrompt: no skill of the library fits the prompt (best: 's', ...)
    >>> SkillLibrary(open_set=None).open_set is None      # off: every prompt is some skill
    True
    """

    def __init__(self, model=None, temperature: float = 0.005, ambiguity_margin: float = 0.003,
                 index=None, open_set="default", rendition_margin: float = 2.0, alignment=None,
                 rendition_ratio: float | None = 1.8, second_rendition: bool = False,
                 rendition_ambiguity_margin: float | None = None, rotation_prior: float | None = None):
        model = plain(model)
        self.open_set = load_open_set(plain(open_set))   # None: every prompt is some skill
        # with an open-set rule, a skill of several renditions also has its own
        # (p2a.skills.open_set.RenditionRule); both must accept. None turns both off
        self.rendition_margin = positive(rendition_margin, "rendition_margin")
        # a skill of several renditions is told apart by a ratio of scores too (None: off;
        # skills of one rendition keep the absolute margin alone)
        if rendition_ratio is not None and positive(rendition_ratio, "rendition_ratio") < 1:
            raise ValueError(f"rendition_ratio must be >= 1 (or None), got {rendition_ratio!r}")
        self.rendition_ratio = None if rendition_ratio is None else float(rendition_ratio)
        # ... and by its second-best rendition: one that fits better than the runner-up skill
        # does too tells the two apart however close their best scores are
        if not isinstance(second_rendition, (bool, np.bool_)):
            raise ValueError(f"second_rendition must be True or False, got {second_rendition!r}")
        self.second_rendition = bool(second_rendition)
        # the ambiguity margin where the best skill has several renditions (None: the same)
        self.rendition_ambiguity_margin = None if rendition_ambiguity_margin is None else positive(
            rendition_ambiguity_margin, "rendition_ambiguity_margin")
        # how much of the alignment's rotation freedom recognition uses: w (1 - cos θ) added
        # to a skill's score, θ the rotation that maps its demonstration onto the prompt (None:
        # fully rotation invariant). A "u" turned by 180° is then not an "n"
        if rotation_prior is not None and not (isinstance(rotation_prior, (int, float))
                                               and not isinstance(rotation_prior, bool)
                                               and np.isfinite(rotation_prior) and rotation_prior >= 0):
            raise ValueError(f"rotation_prior must be a finite number >= 0 (or None), got {rotation_prior!r}")
        self.rotation_prior = None if rotation_prior is None else float(rotation_prior)
        self._rules: dict[str, RenditionRule] = {}
        # a GeoGP library keeps its config (checkpoints need it); any other has None
        self.model_config, self._make = _skill_factory(model)
        if alignment is not None and self.model_config is not None:
            raise ValueError("SkillLibrary alignment= is for predictors other than GeoGP; a GeoGP "
                             "library aligns with its model's (model={'alignment': ...})")
        self.alignment = None if alignment is None else make_alignment(plain(alignment))
        self.temperature = positive(temperature, "temperature")
        self.ambiguity_margin = positive(ambiguity_margin, "ambiguity_margin")
        self.index_settings = _index_settings(index)
        self._skills: dict[str, Predictor] = {}
        self._demos: dict[str, list[np.ndarray]] = {}   # each skill's renditions, first first
        self._index = SignatureIndex(self.index_settings["points"], self.index_settings["prefixes"])

    @classmethod
    def from_config(cls, cfg) -> SkillLibrary:
        """From a dict / OmegaConf node with keys ``model``, ``temperature``, ``ambiguity_margin``."""
        cfg = plain(cfg) or {}
        if not isinstance(cfg, dict):
            raise ValueError(f"SkillLibrary config must be a mapping, got {type(cfg).__name__}")
        unknown = sorted(set(cfg) - {"model", "temperature", "ambiguity_margin", "index", "open_set",
                                     "rendition_margin", "rendition_ratio", "second_rendition",
                                     "rendition_ambiguity_margin", "alignment", "rotation_prior",
                                     "_target_"})
        if unknown:
            raise ValueError(f"unknown SkillLibrary settings {unknown}")
        return cls(**{k: v for k, v in cfg.items() if k != "_target_"})

    # ------------------------------------------------------------------ contents
    @property
    def names(self) -> list[str]:
        return list(self._skills)

    def __len__(self):
        return len(self._skills)

    def __contains__(self, name):
        return name in self._skills

    def __getitem__(self, name) -> Predictor:
        self._check_known(name)
        return self._skills[name]

    def _check_known(self, name):
        if name not in self._skills:
            raise ValueError(f"unknown skill {name!r}; known: {self.names}")

    @property
    def dim(self) -> int | None:
        """The dimension (2 or 3) of the library's skills; None while it is empty."""
        return _curve(next(iter(self._demos.values()))[0]).shape[1] if self._skills else None

    @property
    def _drawings(self) -> bool:
        """Whether a skill of several strokes is in the library (it then classifies by
        matching drawings, :meth:`_classify_drawing`)."""
        return any(isinstance(d[0], Drawing) for d in self._demos.values())

    def add(self, name: str, demo, replace: bool = False) -> None:
        """Fit a skill ``name`` on ``demo`` (T, d), or on a list of renditions of it (each
        (T_k, d)); every skill of a library has the same d. Nothing changes if that fails."""
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"skill name must be a non-empty string, got {name!r}")
        if name in self._skills and not replace:
            raise ValueError(f"skill {name!r} already exists (pass replace=True to refit it)")
        self._put(name, *self._fitted(name, demo))

    def _fitted(self, name: str, demo) -> tuple[Predictor, list[np.ndarray]]:
        """A new skill model fitted on ``demo``, and the renditions it was fitted on."""
        model = self._make().fit(demo)
        if model is None:
            raise ValueError(f"skill {name!r}: fit(demo) returned None; a Predictor's fit "
                             "returns the fitted predictor (self)")
        held = getattr(model, "renditions", None)
        return model, list(held) if isinstance(held, list) else as_renditions(demo)

    def learn(self, name: str, demo) -> int:
        """Add one more rendition ``demo`` (T, d) to skill ``name`` and refit that skill only
        (the renditions it had keep their fitted GPs); returns its number of renditions.
        Learn only from what a person drew: the robot's own completion would teach the skill
        its own prediction. Nothing changes if that fails.

        >>> from p2a.datasets.demos import load_demo
        >>> lib = SkillLibrary(); lib.add("s", load_demo("s"))
        >>> lib.learn("s", 1.1 * load_demo("s")[::2])
        2
        """
        self._check_known(name)
        model = self._skills[name]
        if hasattr(model, "learn"):
            model = copy.copy(model).learn(demo)   # the skill's fitted renditions kept
            held = getattr(model, "renditions", None)
            demos = list(held) if isinstance(held, list) else self._demos[name] + as_renditions(demo)
        else:   # refit on every rendition (a predictor of one demonstration refuses a list)
            model, demos = self._fitted(name, self._demos[name] + as_renditions(demo))
        self._put(name, model, demos)
        return len(demos)

    #: prefix fractions of each rendition scored against the others (RenditionRule)
    RULE_FRACTIONS = (0.2, 0.3, 0.5, 0.7, 0.9)

    def _rule(self, name: str) -> RenditionRule | None:
        """Skill ``name``'s own acceptance rule (None for a skill of one rendition), computed
        from its renditions when first needed."""
        model, demos = self._skills[name], self._demos[name]
        if len(demos) < 2 or isinstance(demos[0], Drawing):   # drawings: the open-set rule only
            return None
        if name not in self._rules:
            strategy, min_prompt = self._strategy(model), _min_prompt(model)
            scores = []
            for j, d in enumerate(demos):
                others = demos[:j] + demos[j + 1:]
                row = []
                for f in self.RULE_FRACTIONS:
                    s = arc_length(d)
                    prompt = d[:max(int(np.searchsorted(s, f * s[-1])) + 1, min_prompt)]
                    row.append(min(a.score for a in strategy.align_many(others, prompt)))
                scores.append(row)
            self._rules[name] = RenditionRule(list(self.RULE_FRACTIONS), scores, self.rendition_margin)
        return self._rules[name]

    def renditions(self, name: str) -> int:
        """How many renditions skill ``name`` was learned from."""
        self._check_known(name)
        return len(self._demos[name])

    def _put(self, name: str, model: Predictor, demos: list[np.ndarray]) -> None:
        self._rules.pop(name, None)
        dim = _curve(demos[0]).shape[1]
        held = next((_curve(d[0]).shape[1] for n, d in self._demos.items() if n != name), dim)
        if held != dim:
            raise ValueError(f"the library holds {held}-D skills; cannot add a "
                             f"{dim}-D demonstration")
        # the index signs planar curves only: a 3-D library aligns every skill
        signatures = (np.stack([self._index.signatures_of(_curve(d)) for d in demos]) if dim == 2
                      else None)
        self._skills[name], self._demos[name] = model, demos   # all built before anything changes
        if signatures is not None:
            self._index.add(name, [_curve(d) for d in demos], signatures)

    def _strategy(self, model) -> AlignmentStrategy:
        """What skills of ``model``'s kind are aligned with (see the module docstring)."""
        if self.alignment is not None:
            return self.alignment
        own = getattr(model, "alignment", None)
        if isinstance(own, AlignmentStrategy):
            return own
        self.alignment = make_alignment("procrustes")   # the default, built when first needed
        return self.alignment

    def _check_prompt(self, prompt) -> np.ndarray:
        model = next(iter(self._skills.values()))
        if hasattr(model, "check_prompt"):
            return model.check_prompt(prompt)
        prompt = as_trajectory(prompt, "prompt", min_len=_min_prompt(model), dim=self.dim)
        require_moving(prompt, "prompt")
        return prompt

    def remove(self, name: str) -> None:
        self._check_known(name)
        del self._skills[name], self._demos[name]
        self._rules.pop(name, None)
        if name in self._index.names:
            self._index.remove(name)

    def rename(self, old: str, new: str) -> None:
        self._check_known(old)
        if not isinstance(new, str) or not new.strip():
            raise ValueError(f"skill name must be a non-empty string, got {new!r}")
        if new in self._skills and new != old:
            raise ValueError(f"skill {new!r} already exists")
        self._skills = {(new if k == old else k): v for k, v in self._skills.items()}
        self._demos = {(new if k == old else k): v for k, v in self._demos.items()}
        self._rules.pop(old, None)
        if old in self._index.names:
            self._index.rename(old, new)

    # ------------------------------------------------------------------ use
    def classify(self, prompt) -> Classification:
        """Score ``prompt`` (k, d) against every skill."""
        if not self._skills:
            raise ValueError("the skill library is empty: add a skill first")
        if self._drawings or isinstance(prompt, Drawing) and (prompt.n_strokes > 1 or prompt.lifted):
            return self._classify_drawing(prompt)
        if isinstance(prompt, Drawing):
            prompt = prompt.strokes[0]
        prompt = self._check_prompt(prompt)
        names = list(self._skills)
        strategy = self._strategy(self._skills[names[0]])   # one factory built all: one alignment
        indexed = len(names) > self.index_settings["above"] and self.dim == 2
        if indexed:
            names = self._index.query(prompt, self.index_settings["candidates"],
                                      TempoPrior.of(strategy))
        # a skill scores by its best rendition
        demos = [r for n in names for r in self._demos[n]]
        owner = [i for i, n in enumerate(names) for _ in self._demos[n]]
        found = strategy.align_many(demos, prompt)
        per_rendition = {}   # as aligned, in rendition order: what complete reuses
        for i, a in zip(owner, found):
            per_rendition.setdefault(names[i], []).append(a)
        if self.rotation_prior:
            found = [_turned(a, self.rotation_prior) for a in found]
        alignments, lengths, every = {}, {}, {}
        for i, a, d in zip(owner, found, demos):
            every.setdefault(names[i], []).append(a.score)
            if names[i] not in alignments or a.score < alignments[names[i]].score:
                alignments[names[i]], lengths[names[i]] = a, len(d)
        scores = {name: a.score for name, a in alignments.items()}
        every = {name: sorted(float(x) for x in v) for name, v in every.items()}
        names = list(scores)
        e = np.array([scores[n] for n in names])
        p = self._shares(e)
        order = np.argsort(e)
        best = names[order[0]]
        several = len(every[best]) > 1   # renditions of the best skill
        margin = (self.rendition_ambiguity_margin if several and self.rendition_ambiguity_margin
                  is not None else self.ambiguity_margin)
        if indexed and several and self.index_settings["margin"] is not None:
            margin = self.index_settings["margin"]   # among many skills (see the module)
        # close to the runner-up, unless several renditions tell the best skill apart
        ambiguous = len(e) > 1 and bool(e[order[1]] - e[order[0]] < margin) and not (several and (
            self.rendition_ratio is not None and e[order[1]] >= self.rendition_ratio * e[order[0]]
            or self.second_rendition and every[best][1] < e[order[1]]))
        fraction = alignments[best].matched_end / lengths[best]
        unknown = self.open_set is not None and (
            self.open_set.unknown(float(e[order[0]]), fraction)
            or self._rule(best) is not None and self._rule(best).unknown(float(e[order[0]]), fraction))
        return Classification(None if unknown else best, scores,
                              {n: float(v) for n, v in zip(names, p)}, ambiguous, alignments,
                              unknown, best, float(fraction), every, per_rendition)

    def _shares(self, e: np.ndarray) -> np.ndarray:
        """The probabilities of scores ``e``: a softmax of −e / ``temperature``."""
        z = np.exp(-(e - e.min()) / self.temperature)
        return z / z.sum()

    def _classify_drawing(self, prompt) -> Classification:
        """:meth:`classify` of a library that holds skills of several strokes, or of a prompt
        of several strokes: every skill's renditions matched as drawings
        (:meth:`p2a.GeoGP.match_drawing`; a one-stroke skill is a drawing of one stroke), no
        signature index; the same probabilities, ambiguity and open-set rule on the match
        scores, the fraction the rule reads being the share of the skill's inked length the
        prompt covers."""
        if self.model_config is None:
            raise ValueError("prompts and skills of several strokes need a library of GeoGP skills")
        found, every = {}, {}
        for name, model in self._skills.items():
            matches = model.match_drawing(prompt)
            if self.rotation_prior:
                matches = [_turned(a, self.rotation_prior) for a in matches]
            matches.sort(key=lambda a: a.score)
            found[name], every[name] = matches[0], [float(a.score) for a in matches]
        names = list(found)
        e = np.array([found[n].score for n in names])
        p = self._shares(e)
        order = np.argsort(e)
        best = names[order[0]]
        ambiguous = len(e) > 1 and bool(e[order[1]] - e[order[0]] < self.ambiguity_margin)
        fraction = float(found[best].fraction)
        unknown = self.open_set is not None and self.open_set.unknown(float(e[order[0]]), fraction)
        return Classification(None if unknown else best, {n: float(found[n].score) for n in names},
                              {n: float(v) for n, v in zip(names, p)}, ambiguous, found,
                              unknown, best, fraction, every)

    def complete(self, prompt, max_steps: int | None = None,
                 stop: bool = True) -> tuple[str, Prediction]:
        """Classify ``prompt`` and predict its rest with the chosen skill; :class:`UnknownPrompt`
        (a ``ValueError`` carrying the classification) when the open-set rule finds that no
        skill fits (its ``classification.best`` says which fits best). An ambiguous prompt
        is completed with the best skill (``pred.info["classification"].committed`` is False)."""
        c = self.classify(prompt)
        if c.unknown:
            raise UnknownPrompt(f"no skill of the library fits the prompt (best: {c.best!r}, score "
                                f"{c.scores[c.best]:.4f} above the open-set threshold)", c)
        model = self._skills[c.skill]
        found = {}
        if isinstance(prompt, Drawing) or self._drawings:
            if getattr(model, "stroke_skills", None) and len(model.stroke_skills) == 1:
                found["alignment"] = c.alignments[c.skill]   # matched already: reused
        elif self._strategy(model) is getattr(model, "alignment", None) and _takes(model.predict,
                                                                                 "alignment"):
            found["alignment"] = c.alignment_for(c.skill)   # aligned already: GeoGP reuses it
        pred = model.predict(prompt, max_steps=max_steps, stop=stop, **found)
        pred.info["classification"] = c
        return c.skill, pred

    # ------------------------------------------------------------------ checkpoints
    def state(self) -> dict:
        """Checkpoint payload of a library of GeoGP skills (``ValueError`` for other predictors:
        they have no checkpoint format)."""
        if self.model_config is None:
            kind = type(next(iter(self._skills.values()))).__name__ if self._skills else "non-GeoGP"
            raise ValueError(f"only a library of GeoGP skills can be saved; this one holds "
                             f"{kind} skills")
        return {"config": {"model": checkpoint.plain_config(asdict(self.model_config)),
                           "temperature": self.temperature,
                           "ambiguity_margin": self.ambiguity_margin,
                           "index": dict(self.index_settings),
                           "open_set": None if self.open_set is None else self.open_set.to_dict(),
                           "rendition_margin": self.rendition_margin,
                           "rendition_ratio": self.rendition_ratio,
                           "second_rendition": self.second_rendition,
                           "rendition_ambiguity_margin": self.rendition_ambiguity_margin,
                           "rotation_prior": self.rotation_prior},
                "names": self.names,
                "skills": [m.state() for m in self._skills.values()],
                "index": _index_state(self._index)}

    @classmethod
    def from_state(cls, state: dict) -> SkillLibrary:
        try:
            stored = dict(state["config"])
            stored["model"] = config_of_state(stored["model"])   # a None stays None
            lib = cls(**stored)
            names, skills = state["names"], state["skills"]
            if len(names) != len(skills):
                raise ValueError("names and skills differ in length")
            lib._skills = {n: GeoGP.from_state(s) for n, s in zip(names, skills)}
            lib._demos = {n: m.renditions for n, m in lib._skills.items()}
            if len({m.dim for m in lib._skills.values()}) > 1:
                raise ValueError("the skills differ in dimension")
            if "index" in state:
                index = state["index"]
                lib._index = SignatureIndex.from_state(
                    {**index, "signatures": checkpoint.to_numpy(index["signatures"])})
                if lib._index.names != [n for n in names if lib._skills[n].dim == 2]:
                    raise ValueError("the index names other skills than the library")
            if "index" not in state or not lib._index.paced or lib._index.rows != sum(
                    len(lib._demos[n]) for n in lib._index.names):
                # a checkpoint from before the index, whose index signed only each skill's
                # first rendition, or without its prefixes' sample counts: sign them now
                lib._index = SignatureIndex(lib.index_settings["points"], lib.index_settings["prefixes"])
                for n, m in lib._skills.items():
                    if m.dim == 2:
                        lib._index.add(n, [_curve(d) for d in lib._demos[n]])
        except (KeyError, TypeError) as exc:
            raise ValueError(f"checkpoint holds no valid SkillLibrary state: {exc!r}") from None
        return lib

    def save(self, path) -> None:
        """Write the whole library (configs, demos, hyperparameters) to one file, atomically."""
        checkpoint.save(path, "SkillLibrary", self.state())

    @classmethod
    def load(cls, path) -> SkillLibrary:
        return cls.from_state(checkpoint.load(path, "SkillLibrary"))

    def __repr__(self):
        return f"SkillLibrary({self.names})"


def _skill_factory(model):
    """``(GeoGP config or None, a zero-argument function building one unfitted skill model)``
    from ``SkillLibrary``'s ``model`` (see the class)."""
    if isinstance(model, GeoGP) or model is GeoGP:
        model = model.config if isinstance(model, GeoGP) else None
    if isinstance(model, dict) and isinstance(model.get("model"), dict):
        model = model["model"]   # a conf/model group entry
    if isinstance(model, dict) and model.get("_target_", GEOGP_TARGETS[0]) not in GEOGP_TARGETS:
        node = dict(model)

        def make():
            from hydra.utils import instantiate

            return instantiate(node, _recursive_=False, _convert_="all")
    elif callable(model) and not isinstance(model, (str, dict, GeoGPConfig)):
        make = model
    elif model is not None and not isinstance(model, (str, dict, GeoGPConfig)):
        check_predictor(model, "SkillLibrary model")
        prototype = copy.deepcopy(model)

        def make():
            return copy.deepcopy(prototype)
    else:
        config = config_from("default" if model is None else model)
        return config, lambda: GeoGP(config)
    try:
        built = make()
    except Exception as exc:  # noqa: BLE001 - hydra wraps a bad node in its own exception
        raise ValueError(f"SkillLibrary model: cannot build one from {model!r}: {exc}") from None
    check_predictor(built, "SkillLibrary model")
    return None, make


def _curve(demo) -> np.ndarray:
    """A rendition as one curve: an array as it is; a drawing's first stroke (what a prompt
    still inside it is compared with), or all its points where that stroke is a dot."""
    if not isinstance(demo, Drawing):
        return demo
    first = demo.strokes[0]
    return first if len(first) >= 3 and np.ptp(first, axis=0).max() > 0 else demo.points


def _turned(found, weight: float):
    """``found`` (an :class:`~p2a.alignment.base.Alignment`) with ``weight`` (1 − cos θ) added
    to its score, θ the angle its similarity turns by (in space: about its axis)."""
    import dataclasses

    R = found.transform.rotation
    cos = R[0, 0] if R.shape[0] == 2 else (np.trace(R) - 1.0) / 2.0
    return dataclasses.replace(found, score=found.score + weight * (1.0 - float(np.clip(cos, -1, 1))))


def _min_prompt(model) -> int:
    """The shortest prompt ``model`` completes (its ``min_prompt``; at least 3)."""
    return max(int(getattr(model, "min_prompt", 3)), 3)


def _takes(fn, keyword: str) -> bool:
    """Whether ``fn`` accepts the keyword argument ``keyword``."""
    try:
        params = inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False
    return keyword in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


def _index_settings(spec) -> dict:
    """``index``: ``{above, candidates, points, prefixes, margin}`` (any subset; see the
    module)."""
    spec = plain(spec) or {}
    if not isinstance(spec, dict):
        raise ValueError(f"SkillLibrary index must be a mapping, got {spec!r}")
    unknown = sorted(set(spec) - {"above", "candidates", "points", "prefixes", "margin"})
    if unknown:
        raise ValueError(f"unknown SkillLibrary index settings {unknown}; known: above, "
                         "candidates, points, prefixes, margin")
    d = {"above": 64, "candidates": 32, "points": 16, "prefixes": 40, "margin": 0.0005, **spec}
    return {"above": positive_int(d["above"], "index.above"),
            "candidates": positive_int(d["candidates"], "index.candidates"),
            "points": positive_int(d["points"], "index.points", minimum=3),
            "prefixes": positive_int(d["prefixes"], "index.prefixes"),
            "margin": None if d["margin"] is None else positive(d["margin"], "index.margin")}


def _index_state(index: SignatureIndex) -> dict:
    st = index.state()
    return {**st, "signatures": checkpoint.to_tensor(st["signatures"])}
