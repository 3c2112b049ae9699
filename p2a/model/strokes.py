"""Skills of several strokes: a GeoGP per stroke, one similarity for the whole drawing.

A :class:`StrokeSkill` is one rendition of a drawing (:class:`~p2a.drawing.Drawing`): each
stroke long enough for the GP's windows gets a one-stroke GeoGP of its own; a short stroke (an
i-dot, a tick) is replayed. A prompt drawing is matched stroke by stroke
(:meth:`StrokeSkill.match`): the prompt's finished strokes correspond to the skill's first
ones, whole, and a stroke still being drawn to the prefix of the next one that its own GeoGP
alignment matches; one least-squares similarity is fitted to all corresponding points, each
stroke resampled by arc length (so pace drops out) to points in proportion to its length.
The prediction (:meth:`StrokeSkill.predict`) is the rest of the current stroke, rolled out by
its GeoGP with that similarity, and each remaining stroke mapped by it, at the prompt's
pace; the pen-up times between them are the demonstration's, at that pace. The tube reads
the model's calibration with the inked length predicted so far as its horizon (pen-up
travel does not count) and the current stroke's GP spread, held over the strokes after it.

A prompt still inside the first stroke is predicted by the first stroke's GeoGP exactly as a
one-stroke skill would predict it. Strokes are assumed to come in the demonstration's order;
a finished stroke drawn in the other direction is matched reversed (``info["reversed"]``).
A prompt with more strokes than the skill scores :data:`EXTRA_STROKE_PENALTY` worse per stroke
(the stroke count is evidence, not a filter) and has nothing left to predict.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from p2a.alignment.base import Alignment
from p2a.alignment.point_cloud import cloud_points, match_clouds
from p2a.alignment.procrustes import fit_points
from p2a.drawing import Drawing
from p2a.geometry.paths import arc_length, arc_length_resample, path_length
from p2a.geometry.similarity import Similarity
from p2a.model.renditions import KEEP_WEIGHT, _warped, rendition_weights
from p2a.prediction import Prediction
from p2a.uncertainty import TubeInputs

#: corresponding points per drawing, shared among the strokes by their length
MATCH_POINTS = 64
#: the fewest corresponding points a stroke gets (a dot's)
STROKE_POINTS = 4
#: added to a skill's score for each prompt stroke beyond the skill's strokes
EXTRA_STROKE_PENALTY = 0.1


@dataclass(frozen=True)
class StrokeMatch:
    """How a prompt drawing lies on a skill's drawing.

    ``transform``: demo frame -> prompt frame; ``residual``: mean distance of corresponding
    points over the prompt's inked length; ``score``: the residual plus the extra-stroke
    penalty; ``done``: skill strokes the prompt has finished; ``current``: the skill stroke
    the prompt is inside (None: at a lift, or beyond the skill's strokes); ``matched_length``:
    samples of that stroke matched; ``pace``: prompt sample intervals per demo interval; ``extra``:
    prompt strokes beyond the skill's; ``fraction``: share of the skill's inked length the
    prompt covers; ``reversed``: per finished stroke, matched in the other direction;
    ``alignment``: the first stroke's own GeoGP alignment where the prompt is inside it."""

    transform: Similarity
    residual: float
    score: float
    done: int
    current: int | None
    matched_length: int
    pace: float
    extra: int
    fraction: float
    reversed: tuple[bool, ...] = ()
    alignment: Alignment | None = None


def _point_counts(lengths, total: float) -> list[int]:
    total = max(total, 1e-300)
    return [max(STROKE_POINTS, int(round(MATCH_POINTS * length / total))) for length in lengths]


def _retimed(path: np.ndarray, pace: float) -> np.ndarray:
    """``path`` (n, d) sampled at the demo's pace resampled to ``pace`` prompt samples per
    demo sample, by sample index (its first and last sample kept)."""
    if abs(pace - 1.0) < 1e-9 or len(path) < 2:
        return path
    return _on_samples(path, max(2, int(round((len(path) - 1) * pace)) + 1))


def _on_samples(path: np.ndarray, n: int) -> np.ndarray:
    """``path`` (m, d) read at ``n`` samples evenly spread over its sample index."""
    if len(path) == n or n == 0:
        return path[:n]
    return _warped(path, np.linspace(0.0, len(path) - 1, n))


class StrokeSkill:
    """One rendition of a skill of several strokes.

    ``drawing``: the demonstration (a :class:`~p2a.drawing.Drawing`); ``models``: per stroke
    its fitted one-stroke GeoGP, or None for a stroke too short for the GP's windows (it is
    replayed; a drawing of short strokes only is replayed whole); ``owner``: the GeoGP whose
    config (misfit threshold) and tube calibration the predictions use. Built by
    :meth:`p2a.GeoGP.fit` from a drawing of several strokes.

    >>> import numpy as np
    >>> from p2a import Drawing, GeoGP
    >>> from p2a.datasets.demos import load_demo
    >>> s = load_demo("s")
    >>> d = Drawing([s, s[-1] + [0.02, 0.0] + 0.3 * (s[:20] - s[0])])
    >>> skill = GeoGP().fit(d).stroke_skills[0]
    >>> [m is not None for m in skill.models]
    [True, True]
    >>> skill.match(d.cut(0.5)).current, skill.match(Drawing([s], lifted=True)).done
    (0, 1)
    """

    def __init__(self, drawing: Drawing, models: list, owner):
        self.drawing, self.models = drawing, list(models)
        self.config, self.calibration = owner.config, owner.calibration
        self.lengths = drawing.stroke_lengths
        self.cloud = cloud_points(drawing.strokes)

    @property
    def n_strokes(self) -> int:
        return self.drawing.n_strokes

    # ------------------------------------------------------------------ match
    def match(self, prompt: Drawing) -> StrokeMatch:
        """Where ``prompt`` lies on this skill (see the module): stroke by stroke, and — for a
        prompt that ended at a lift — as the whole drawing in its own strokes
        (:meth:`match_whole`), whichever fits better."""
        found = self._match_strokes(prompt)
        if prompt.lifted:
            whole = self.match_whole(prompt)
            if whole.score < found.score:
                return whole
        return found

    def match_whole(self, prompt: Drawing) -> StrokeMatch:
        """``prompt`` as the whole drawing, drawn in strokes of its own number, order and
        direction: the inked points of both laid on each other
        (:func:`~p2a.alignment.point_cloud.match_clouds`); nothing is left to draw."""
        T, misfit = match_clouds(self.cloud, cloud_points(prompt.strokes), prompt.arc_length)
        drawn = len(prompt) - prompt.n_strokes
        demo = len(self.drawing) - self.n_strokes
        return StrokeMatch(T, misfit, misfit, self.n_strokes, None, 0,
                           drawn / demo if drawn > 0 and demo > 0 else 1.0, 0, 1.0, (), None)

    def _match_strokes(self, prompt: Drawing) -> StrokeMatch:
        strokes = prompt.strokes
        finished = len(strokes) if prompt.lifted else len(strokes) - 1
        n = self.n_strokes
        done = min(finished, n)
        extra = max(0, len(strokes) - n)
        partial = None if prompt.lifted or finished >= n else strokes[-1]
        if done == 0 and partial is not None:
            first = self._first_stroke(partial)
            if first is not None:
                return first
        pairs = [(self.drawing.strokes[i], strokes[i]) for i in range(done)]
        L = 0
        if partial is not None:
            L = self._matched_length(done, partial, pairs)
            pairs.append((self.drawing.strokes[done][:L], partial))
        T, dist, flips = self._joint_fit(pairs, done)
        ink = max(sum(path_length(s) for s in strokes[:done + (partial is not None)]), 1e-300)
        residual = float(dist.mean()) / ink
        covered = float(self.lengths[:done].sum()) + (path_length(self.drawing.strokes[done][:L])
                                                     if partial is not None else 0.0)
        return StrokeMatch(T, residual, residual + EXTRA_STROKE_PENALTY * extra, done,
                           done if partial is not None else None, L,
                           _pace(pairs) or 1.0, extra, covered / max(self.lengths.sum(), 1e-300),
                           tuple(flips))

    def _first_stroke(self, partial: np.ndarray) -> StrokeMatch | None:
        """The match of a prompt inside the first stroke: that stroke's own GeoGP alignment
        (None where the stroke has no model or the prompt is too short for it)."""
        model = self.models[0]
        if model is None or not _predictable(model, partial):
            return None
        found = model.align(partial)
        L = found.matched_end
        covered = path_length(self.drawing.strokes[0][:L]) / max(self.lengths.sum(), 1e-300)
        return StrokeMatch(found.transform, float(found.residual), float(found.score), 0, 0, L,
                           (len(partial) - 1) / max(found.matched_length - 1, 1), 0, covered, (), found)

    def _matched_length(self, index: int, partial: np.ndarray, pairs) -> int:
        """Samples of skill stroke ``index`` that the stroke being drawn, ``partial``, matches:
        its GeoGP alignment's prefix where the stroke has a model and ``partial`` is long
        enough, else the prefix whose length, scaled by the finished strokes' similarity,
        is ``partial``'s."""
        stroke, model = self.drawing.strokes[index], self.models[index]
        if model is not None and _predictable(model, partial):
            found = model.align(partial)
            # also at the finished strokes' pace, where that fits better: the alignment's tempo
            # prior then sees the demo's pace (a person's pace may differ between strokes)
            pace = _pace(pairs)
            timed = None if pace is None else _retimed(partial, 1.0 / pace)
            if timed is not None and len(timed) != len(partial) and _predictable(model, timed):
                paced = model.align(timed)
                if paced.score < found.score:
                    found = paced
            return int(found.matched_end)
        scale = self._joint_fit(pairs, len(pairs))[0].scale if pairs else 1.0
        s = arc_length(stroke) * scale
        drawn = path_length(partial) * (1 - 1e-9)      # a tie is the sample reached, not the next
        return int(min(len(stroke), max(1, np.searchsorted(s, drawn) + 1)))

    def _joint_fit(self, pairs, finished: int):
        """One similarity for all (demo part, prompt part) ``pairs``; each of the first
        ``finished`` parts is tried reversed too, kept so where that fits better (one pass,
        in drawing order). Returns (similarity, distances of corresponding points, flips)."""
        flips = [False] * finished
        counts = _point_counts([path_length(d) for d, _ in pairs], sum(path_length(d) for d, _ in pairs))

        def fit(flags):
            src = np.concatenate([arc_length_resample(d, c) for (d, _), c in zip(pairs, counts)])
            dst = np.concatenate([arc_length_resample(p[::-1] if i < finished and flags[i] else p, c)
                                  for i, ((_, p), c) in enumerate(zip(pairs, counts))])
            return fit_points(src, dst)

        try:
            T, dist = fit(flips)
        except ValueError:      # the matched prompt parts are one point (dots): nothing to fit
            return Similarity.identity(pairs[0][1].shape[1]), np.array([np.inf]), flips
        for i in range(finished if finished > 1 or len(pairs) > 1 else 0):
            trial = flips.copy()
            trial[i] = True
            T2, d2 = fit(trial)
            if d2.mean() < dist.mean() * (1 - 1e-9):
                T, dist, flips = T2, d2, trial
        return T, dist, flips

    # ------------------------------------------------------------------ predict
    def predict(self, prompt: Drawing, max_steps: int | None = None, stop: bool = True,
                found: StrokeMatch | None = None) -> Prediction:
        """The rest of the drawing after ``prompt`` (``found``: its match, if computed)."""
        m = self.match(prompt) if found is None else found
        d = prompt.dim
        current = self._current_rest(prompt, m, stop, max_steps)
        later_from = m.current + 1 if m.current is not None else m.done
        later = [] if m.extra else [_retimed(m.transform.apply(s), m.pace)
                                    for s in self.drawing.strokes[later_from:]]
        pieces = [np.zeros((0, d)) if current is None else current.positions] + later
        if m.extra or (m.current is None and not later):
            pieces = [np.zeros((0, d))]
        gaps = self.drawing.gaps[(m.current if m.current is not None else m.done - 1):][:len(pieces) - 1]
        pen_up = [None if g is None else g * m.pace for g in gaps]
        return _assembled(prompt, m, current, pieces, pen_up, self, max_steps)

    def _current_rest(self, prompt: Drawing, m: StrokeMatch, stop: bool,
                      max_steps: int | None = None) -> Prediction | None:
        """The rest of the stroke being drawn, as a one-stroke prediction of at most
        ``max_steps`` samples (the rollout capped as a one-stroke skill's is; None at a lift)."""
        if m.current is None or m.extra:
            return None
        partial, model = prompt.strokes[-1], self.models[m.current]
        if m.alignment is not None:   # inside the first stroke: as a one-stroke skill predicts
            return model.predict(partial, max_steps, stop=stop)
        if model is not None and _predictable(model, partial):
            given = Alignment(m.transform, m.residual, m.matched_length)
            return model.predict(partial, max_steps, stop=stop, alignment=given)
        rest = _retimed(m.transform.apply(self.drawing.strokes[m.current][m.matched_length - 1:]),
                        m.pace)[1:]
        rest = rest if max_steps is None else rest[:int(max_steps)]
        return Prediction(rest, np.zeros((len(rest), d_xi(prompt.dim))), "converged", m.transform,
                          {"replayed": True})


def _pace(pairs) -> float | None:
    """Prompt sample intervals per demo interval over the (demo, prompt) stroke ``pairs``
    (None where there are none to tell)."""
    drawn = sum(len(p) - 1 for _, p in pairs)
    demo = sum(len(d) - 1 for d, _ in pairs)
    return drawn / demo if drawn > 0 and demo > 0 else None


def d_xi(dim: int) -> int:
    """Outputs of a GeoGP's features (1 + d): the std's width."""
    return 1 + dim


def _predictable(model, partial: np.ndarray) -> bool:
    """Whether ``model`` takes ``partial`` as a prompt (:meth:`p2a.GeoGP.check_prompt`: enough
    samples, and it moves)."""
    try:
        model.check_prompt(partial)
    except ValueError:
        return False
    return True


def _inked_horizon(start: np.ndarray, pieces) -> np.ndarray:
    """The inked length predicted up to each sample of ``pieces`` (the current stroke's rest
    from ``start``, then the strokes): pen-up travel does not count, as the tube's horizon."""
    out, done = [], 0.0
    for i, piece in enumerate(pieces):
        if not len(piece):
            continue
        path = np.vstack([start, piece]) if i == 0 else piece
        s = arc_length(path)
        out.append(done + (s[1:] if i == 0 else s))
        done = float(out[-1][-1])
    return np.concatenate(out) if out else np.zeros(0)


def _assembled(prompt: Drawing, m: StrokeMatch, current, pieces, pen_up, skill, max_steps):
    """The :class:`Prediction` of the strokes ``pieces`` (the current stroke's rest first)."""
    d = prompt.dim
    positions = np.concatenate(pieces)
    width = current.std.shape[1] if current is not None else d_xi(d)
    std = np.zeros((len(positions), width))
    ink = sum(path_length(s) for s in prompt.strokes)
    own = np.zeros(len(positions))
    if current is not None and current.steps:
        std[:current.steps] = current.std
        if current.tube_inputs is not None:
            own[:current.steps] = current.tube_inputs.spread * current.tube_inputs.path_length
            own[current.steps:] = own[current.steps - 1]
    reason = "converged" if current is None or current.stop_reason == "converged" else current.stop_reason
    threshold = skill.config.misfit_threshold
    info = dict(current.info) if current is not None else {}
    info.update(residual=m.residual, score=m.score, strokes_done=m.done, current_stroke=m.current,
                strokes_left=len(pieces) - 1, pen_up=pen_up,
                reversed=list(m.reversed), extra_strokes=m.extra, pace=m.pace,
                fits=not m.extra and (threshold is None or m.residual <= threshold))
    if m.extra:
        info["misfit_note"] = (f"the prompt has {m.extra} more stroke{'s' if m.extra > 1 else ''} "
                               f"than the skill")
    elif not info["fits"]:
        info["misfit_note"] = (f"the prompt does not fit the skill: misfit {m.residual:.3g} > "
                               f"misfit_threshold {threshold:g}")
    else:
        info.pop("misfit_note", None)
    horizon = _inked_horizon(prompt.strokes[-1][-1], pieces) / max(ink, 1e-300)
    inputs = TubeInputs(max(ink, 1e-300), m.residual, own / max(ink, 1e-300), horizon)
    pred = Prediction(positions, std, reason, m.transform, info, inputs, skill.calibration,
                      tuple(len(p) for p in pieces))
    return pred if max_steps is None else pred.truncated(int(max_steps))


def skills_of(model) -> list[StrokeSkill]:
    """The renditions of the GeoGP ``model`` as stroke skills: its own, or — a one-stroke
    skill — each rendition as a drawing of one stroke, predicted by a copy of its model."""
    import copy

    if model.stroke_skills:
        return list(model.stroke_skills)
    out = []
    for m in [model] + model.others:
        core = copy.copy(m)
        core.others, core.stroke_skills = [], []
        out.append(StrokeSkill(Drawing([m.demo]), [core], model))
    return out


def predict_drawing(model, prompt: Drawing, max_steps: int | None, stop: bool,
                    found: StrokeMatch | None = None) -> Prediction:
    """:meth:`p2a.GeoGP.predict` of a drawing: each rendition matched (:meth:`StrokeSkill.match`;
    ``found``, a match of ``prompt`` computed already, is used with one rendition only),
    and with several, the predictions of those whose weight counts (the renditions' weights of
    :func:`~p2a.model.renditions.rendition_weights` over the match scores) and whose strokes
    line up with the best one's averaged stroke by stroke, each stroke on the best one's
    samples (by sample index); the spread between them widens the tube as in
    :func:`~p2a.model.renditions.combine`."""
    if found is not None and not isinstance(found, StrokeMatch):
        raise ValueError(f"a drawing is predicted from a StrokeMatch (GeoGP.match_drawing), not "
                         f"a {type(found).__name__}")
    skills = skills_of(model)
    if len(skills) == 1:
        return skills[0].predict(prompt, max_steps, stop, found=found)
    matches = [s.match(prompt) for s in skills]
    w = rendition_weights([m.score for m in matches], model.config.renditions["temperature"])
    best = int(np.argmax(w))
    preds = {k: s.predict(prompt, None, stop, found=m) for k, (s, m) in enumerate(zip(skills, matches))
             if w[k] > KEEP_WEIGHT or k == best}
    b = preds[best]
    sizes = b.stroke_sizes
    keep = [k for k, p in preds.items() if len(p.stroke_sizes) == len(sizes)
            and all((x == 0) == (y == 0) for x, y in zip(p.stroke_sizes, sizes))]
    wk = w[keep] / w[keep].sum()
    pieces = [np.stack([_on_samples(preds[k].strokes[j], n) for k in keep])
              for j, n in enumerate(sizes)]
    mean = [np.einsum("k,knd->nd", wk, p) for p in pieces]
    between = np.concatenate([np.sqrt(np.einsum("k,kn->n", wk, np.sum((p - m) ** 2, axis=2)))
                              for p, m in zip(pieces, mean)]) if len(b.positions) else np.zeros(0)
    info = dict(b.info)
    info.update(rendition=best, rendition_weights=w.tolist(), between_std=between)
    t = b.tube_inputs
    inputs = TubeInputs(t.path_length, t.misfit, np.sqrt(t.spread ** 2 + (between / t.path_length) ** 2),
                        t.horizon)
    pred = Prediction(np.concatenate(mean), b.std, b.stop_reason, b.transform, info, inputs,
                      b.calibration, sizes)
    return pred if max_steps is None else pred.truncated(int(max_steps))


def drawings_state(skills: list[StrokeSkill]) -> list[dict]:
    """Checkpoint payload of the stroke skills: each drawing's strokes, gaps and per-stroke
    GP raw state (None for a replayed stroke)."""
    from p2a import checkpoint

    return [{"strokes": [checkpoint.to_tensor(x) for x in s.drawing.strokes],
             "gaps": [-1.0 if g is None else float(g) for g in s.drawing.gaps],
             "gp": [None if m is None else m.gp.raw_state() for m in s.models]} for s in skills]


def drawings_of_state(state: list[dict]) -> tuple[list[Drawing], list[list]]:
    """The drawings and per-stroke raw GP states that :func:`drawings_state` wrote."""
    from p2a import checkpoint

    drawings = [Drawing([checkpoint.to_numpy(x) for x in d["strokes"]],
                        [None if g < 0 else g for g in d["gaps"]]) for d in state]
    return drawings, [[None if g is None else dict(g) for g in d["gp"]] for d in state]


__all__ = ["StrokeSkill", "StrokeMatch", "EXTRA_STROKE_PENALTY", "skills_of", "predict_drawing"]
