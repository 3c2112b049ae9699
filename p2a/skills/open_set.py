"""Open-set recognition: when no skill of a library fits a prompt well enough, say so.

A skill library always has a best-fitting skill; for a prompt of a shape that is not in the
library that best fit is simply the least bad one. :class:`OpenSetRule` decides whether the
best fit is good enough to be a *known* skill: the prompt is ``unknown`` when its best score
(the scale-free misfit e of :mod:`p2a.skills.library`) exceeds a threshold τ that depends on how much
of the best skill the prompt covers (its matched fraction: a short prompt fits many things
closely, a long one only its own skill). The thresholds are not hand-set: τ in each band of
matched fraction is the ``quantile`` (default 2 %) of the best scores that prompts of shapes
*absent* from the library reached on the development half (:func:`fit_open_set`), so that
about that share of absent prompts would pass as known there. ``python -m
experiments.open_set`` fits the bundled rule (``p2a/_open_set/default.json``) and reports
the test half once.

    >>> rule = OpenSetRule(edges=[0.0, 0.5, 1.0], thresholds=[0.01, 0.02])
    >>> rule.unknown(0.015, 0.3), rule.unknown(0.015, 0.8)
    (True, False)
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from importlib import resources

import numpy as np

__all__ = ["OpenSetRule", "RenditionRule", "fit_open_set", "load_open_set", "threshold_ceiling"]


def _bands(edges, fractions) -> np.ndarray:
    """The band (between ``edges``) of each matched fraction; one past the last edge falls in
    the last band, one below the first in the first."""
    return np.clip(np.searchsorted(edges, np.asarray(fractions, float), side="right") - 1, 0,
                   len(edges) - 2)


@dataclass
class OpenSetRule:
    """Thresholds (B,) on the best score, one per band of matched fraction between ``edges``
    (B + 1,), ascending from 0 to 1 (a fraction past the last edge uses the last band)."""

    edges: list
    thresholds: list
    name: str = "custom"
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        e, t = np.asarray(self.edges, float), np.asarray(self.thresholds, float)
        if e.ndim != 1 or len(e) < 2 or np.any(np.diff(e) <= 0) or e[0] != 0.0:
            raise ValueError(f"open-set edges must rise from 0, got {self.edges!r}")
        if t.shape != (len(e) - 1,) or not np.all(np.isfinite(t)) or np.any(t < 0):
            raise ValueError(f"open-set thresholds must be {len(e) - 1} finite values >= 0, "
                             f"got {self.thresholds!r}")
        self.edges, self.thresholds = [float(v) for v in e], [float(v) for v in t]

    def threshold(self, fraction: float) -> float:
        """τ for a prompt covering ``fraction`` of its best skill."""
        return self.thresholds[int(_bands(self.edges, float(fraction)))]

    def unknown(self, score: float, fraction: float) -> bool:
        """Whether a best score ``score`` at matched ``fraction`` is too poor to be known."""
        return bool(score > self.threshold(fraction))

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class RenditionRule:
    """A skill's own acceptance rule, from its renditions: each rendition's prefixes at
    ``fractions`` (F,), scored against the other renditions as a prompt is against the skill
    (leave one rendition out), give ``scores`` (K, F) — how a new rendition of this skill
    scores. A prompt whose best score exceeds ``margin`` × the largest of them at the nearest
    fraction is not this skill. The skill's own spread sets the bar: a consistently drawn skill
    accepts only close fits, a loosely drawn one more.

    >>> rule = RenditionRule([0.3, 0.7], [[0.01, 0.004], [0.02, 0.006]], margin=1.5)
    >>> rule.unknown(0.02, 0.25), rule.unknown(0.02, 0.8)
    (False, True)
    """

    fractions: list
    scores: list
    margin: float = 1.5

    def __post_init__(self):
        self.fractions = [float(f) for f in self.fractions]
        a = np.asarray(self.scores, float)
        if a.ndim != 2 or a.shape[1] != len(self.fractions) or not np.all(np.isfinite(a)):
            raise ValueError(f"rendition scores must be finite, (K, {len(self.fractions)}), got {a.shape}")
        self.scores = a

    def threshold(self, fraction: float) -> float:
        j = int(np.argmin(np.abs(np.asarray(self.fractions) - float(fraction))))
        return float(self.margin * self.scores[:, j].max())

    def unknown(self, score: float, fraction: float) -> bool:
        return bool(score > self.threshold(fraction))


def fit_open_set(absent: list[tuple[float, float]], edges, quantile: float = 0.02,
                 name: str = "default", info: dict | None = None) -> OpenSetRule:
    """The rule from (best score, matched fraction) pairs of prompts of *absent* shapes: per
    band, τ = the ``quantile`` of their best scores (a band with fewer than 20 of them takes the
    quantile over all)."""
    a = np.asarray(absent, float).reshape(-1, 2)
    if len(a) < 20:
        raise ValueError(f"need at least 20 absent-shape prompts to fit an open-set rule, got {len(a)}")
    edges = [float(v) for v in edges]
    overall = float(np.quantile(a[:, 0], quantile))
    band = _bands(edges, a[:, 1])
    thresholds = [float(np.quantile(a[band == b, 0], quantile)) if np.sum(band == b) >= 20
                  else overall for b in range(len(edges) - 1)]
    return OpenSetRule(edges, thresholds, name, dict(info or {}, quantile=quantile,
                                                    prompts=int(len(a))))


def threshold_ceiling(absent, known, edges, share: float = 0.02) -> dict:
    """The most prompts of known shapes that *any* per-band thresholds could commit while at
    most ``share`` of the absent-shape prompts commit: the ceiling of every rule of
    :class:`OpenSetRule`'s form, its thresholds chosen on these very prompts (an oracle).

    ``absent``: (best score, matched fraction) of absent-shape prompts; ``known``: the same of
    known-shape prompts whose best skill is the right one (the only ones a rule can commit
    correctly). Admitting an absent prompt lifts its band's threshold to the next absent
    score there, so the lowest ones of each band go first; a small dynamic programme shares
    the ⌊share × absent⌋ admissions between the bands. Returns ``committed`` (known prompts
    strictly below their band's threshold) and ``allowed`` (absent prompts let through).

    >>> threshold_ceiling([(0.02, 0.5), (0.03, 0.5)], [(0.01, 0.5), (0.025, 0.5)], [0, 1], 0.5)
    {'committed': 2, 'allowed': 1}
    """
    a = np.asarray(absent, float).reshape(-1, 2)
    k = np.asarray(known, float).reshape(-1, 2)
    edges = np.asarray(edges, float)
    allowed = int(np.floor(share * len(a) + 1e-9))
    ba, bk = _bands(edges, a[:, 1]), _bands(edges, k[:, 1])
    best = np.zeros(allowed + 1, int)            # most known commits with j admissions so far
    for b in range(len(edges) - 1):
        cut = np.append(np.sort(a[ba == b, 0]), np.inf)   # threshold after j admissions: cut[j]
        scores = k[bk == b, 0]
        gain = [int(np.sum(scores < cut[min(j, len(cut) - 1)])) for j in range(allowed + 1)]
        best = np.array([max(best[i - j] + gain[j] for j in range(i + 1))
                         for i in range(allowed + 1)])
    return {"committed": int(best[-1]), "allowed": allowed}


def load_open_set(spec) -> OpenSetRule | None:
    """None, an :class:`OpenSetRule`, its dict, or a bundled name (``p2a/_open_set/<name>.json``)."""
    if spec is None or isinstance(spec, OpenSetRule):
        return spec
    if isinstance(spec, dict):
        return OpenSetRule(**spec)
    if isinstance(spec, str):
        try:
            text = resources.files("p2a._open_set").joinpath(f"{spec}.json").read_text()
        except (FileNotFoundError, ModuleNotFoundError):
            try:
                known = sorted(p.name[:-5] for p in resources.files("p2a._open_set").iterdir()
                               if p.name.endswith(".json"))
            except ModuleNotFoundError:
                known = []
            raise ValueError(f"no bundled open-set rule named {spec!r}; known: {known}") from None
        return OpenSetRule(**json.loads(text))
    raise ValueError(f"open_set must be None, a bundled name, a dict or an OpenSetRule, got {spec!r}")
