"""Drawings of several strokes: the protocols of ``python -m experiments.strokes``.

Omniglot (:mod:`p2a.datasets.omniglot`) has every character drawn once by 20 drawers, pen
lifts and all. A character takes part where one drawer's drawing has at least two strokes and
a first stroke of at least ``min_first`` samples at the model's rate (so its GeoGP can be
fitted): the *template* is the first such drawer from ``reference`` on, cyclically
(:func:`template_drawer`). Three protocols:

- :func:`exact_cases`: each template drawing (and, where :mod:`p2a.datasets.compound_corpus`
  has ``word_drawing``, each pen-lift word of the half) moved by a random similarity and cut
  at fractions of its inked arc length (:meth:`p2a.drawing.Drawing.cut`) and exactly at each
  lift (the end of stroke i, the pen up); the skill is the unmoved drawing itself.
- :func:`people_cases`: the template drawing is the skill (K = 1; K = 3 adds the next two
  drawers whose drawings have as many strokes), the prompts are the Omniglot drawings of the
  character by the remaining drawers, moved and cut.
- :func:`recognition_cases`: one library per alphabet of its template drawings, prompted by
  every other drawer's drawing of each character (any stroke count), moved (turned by at most
  ``max_turn``) and cut.

**The metrics.** :func:`stroke_error` is the error of a predicted drawing stroke by stroke:
with ``e_j = shape_error(true stroke j, predicted stroke j)`` (:func:`p2a.metrics.shape_error`:
the mean distance of the two curves resampled to 100 points by arc length, over the true
curve's length) and ``l_j`` the true stroke's inked length, it is ``Σ l_j e_j / Σ l_j`` — the
arc-length-weighted mean, i.e. the sum of the strokes' mean distances over the inked length of
the whole rest, so it is relative to the size of what is left to draw, as the shape error of
one stroke is. Stroke 0 is the rest of the stroke being drawn (empty at a lift), compared
with the prompt's last sample put in front of both. Where the number of predicted strokes is
not the true one the strokes cannot be paired and the joined error stands in.
:func:`joined_error` compares two drawings as single paths: the prompt's last sample, then
the strokes one after the other, each pen-up move a straight segment — the same curve a
path with its pen-up moves drawn in sample by sample
(:meth:`~p2a.datasets.omniglot.OmniglotDrawing.joined`) makes, so a predictor of joined
strokes (replay) and one of drawings (GeoGP) are measured alike.

Randomness is a pure function of the seed and the case's names, as in :mod:`p2a.bench.cases`.

    >>> import numpy as np
    >>> bar = np.c_[np.linspace(0.0, 1.0, 11), np.zeros(11)]
    >>> true = [bar[6:], bar + [0.0, 1.0]]
    >>> stroke_error(bar[5], true, [bar[6:], bar + [0.0, 1.0]])
    (0.0, True)
    >>> round(stroke_error(bar[5], true, [bar[6:], bar + [0.0, 1.1]])[0], 4)   # 0.1 off over 1.5
    0.0667
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from p2a.bench.cases import _rng, random_similarity
from p2a.drawing import Drawing
from p2a.geometry.similarity import Similarity

__all__ = ["StrokeCase", "template_drawer", "drawing_of", "rest_of", "exact_cases", "people_cases",
           "rendition_drawers", "recognition_cases", "stroke_error", "joined_error", "exact_row",
           "people_rows", "summarise_exact", "summarise_people", "summarise_recognition"]

#: the model's rate (samples per second) the drawings are resampled to
RATE = 20.0
#: fewest samples of a template's first stroke at :data:`RATE`
MIN_FIRST = 15


@dataclass(frozen=True)
class StrokeCase:
    """One prompt drawing and the rest of its drawing: ``prompt`` (a :class:`Drawing`) and
    ``truth`` (the true strokes after it: the rest of the prompt's last stroke first, empty
    at a lift, then each later stroke) in the prompt's frame; ``demo`` the skill's drawing
    (unmoved); ``cut`` says where it was cut ("30%", or "lift 1": at the end of stroke 1);
    ``joined_prompt`` / ``joined_truth``: the prompter's drawing with its pen-up moves drawn
    in (Omniglot only), cut at the same inked sample."""

    case_id: str
    source: str
    alphabet: str
    character: str
    reference: int
    drawer: int
    cut: str
    fraction: float
    prompt: Drawing = field(repr=False)
    truth: tuple = field(repr=False)
    demo: Drawing = field(repr=False)
    similarity: Similarity = field(repr=False)
    joined_prompt: np.ndarray | None = field(default=None, repr=False)


def _alphabets(data, half: str, alphabets=None) -> list[str]:
    names = [a for a in data.alphabets if data.drawings(alphabet=a)[0].half == half]
    return names if alphabets is None else [a for a in names if a in set(alphabets)]


def _characters(data, alphabet: str, limit: int | None) -> list[str]:
    chars = data.characters(alphabet)
    return chars if limit is None else chars[:int(limit)]


def drawing_of(d, rate: float = RATE) -> Drawing:
    """An Omniglot drawing as a :class:`Drawing` at ``rate``: its own ``drawing(rate)`` where
    the dataset has one, else built from its strokes and pen-up gaps.

    >>> from p2a.datasets.omniglot import load_omniglot
    >>> drawing_of(load_omniglot().drawings(alphabet="Latin", character="character01", drawer=1)[0])
    Drawing(2 strokes of [7, 32] samples, d=2)
    """
    if hasattr(d, "drawing"):
        return d.drawing(rate)
    return Drawing(d.strokes(rate), d.pen_up_gaps())


def _fits(d, rate: float, min_first: int) -> bool:
    return d.n_strokes >= 2 and len(d.strokes(rate)[0]) >= min_first


def template_drawer(data, alphabet: str, character: str, first: int = 1, rate: float = RATE,
                    min_first: int = MIN_FIRST, skip=()):
    """The first drawing of ``character`` from drawer ``first`` on (cyclically, drawers in
    ``skip`` left out) with at least two strokes and ``min_first`` samples in the first;
    None if no drawer has one.

    >>> from p2a.datasets.omniglot import load_omniglot
    >>> template_drawer(load_omniglot(), "Latin", "character01").drawer   # drawer 1's 1st has 7
    6
    """
    by = {d.drawer: d for d in data.drawings(alphabet=alphabet, character=character)}
    for j in range(20):
        drawer = (first + j - 1) % 20 + 1
        d = by.get(drawer)
        if d is not None and drawer not in skip and _fits(d, rate, min_first):
            return d
    return None


def rest_of(drawing: Drawing, prompt: Drawing) -> tuple:
    """The strokes of ``drawing`` after its prefix ``prompt``: the rest of the prompt's last
    stroke (empty at a lift), then every later stroke.

    >>> import numpy as np
    >>> bar = np.c_[np.arange(5.0), np.zeros(5)]
    >>> d = Drawing([bar, bar + [0, 1]])
    >>> [len(s) for s in rest_of(d, d.cut(0.25))], [len(s) for s in rest_of(d, d.cut(0.5))]
    ([2, 5], [0, 5])
    """
    i = prompt.n_strokes - 1
    k = len(prompt.strokes[-1])
    current = drawing.strokes[i][len(drawing.strokes[i]) if prompt.lifted else k:]
    return (current, *drawing.strokes[i + 1:])


def _lift_prompt(drawing: Drawing, i: int) -> Drawing:
    """``drawing`` up to the end of its stroke ``i``, the pen up."""
    return Drawing(drawing.strokes[:i + 1], drawing.gaps[:i], lifted=True)


def _moved(rng, drawing: Drawing, max_turn: float = np.pi) -> tuple[Drawing, Similarity]:
    """``drawing`` moved by a random similarity: scale 0.5–2 (log-uniform), a turn within
    ``max_turn``, an offset within the drawing's size on each axis."""
    pts = drawing.points
    size = float(np.ptp(pts, axis=0).max()) or 1.0
    T = random_similarity(rng, drawing.dim, translation_range=size, rotate=False)
    T = Similarity(T.scale, float(rng.uniform(-max_turn, max_turn)), T.translation)
    return drawing.moved(T), T


def _cuts(moved: Drawing, fractions, lifts: bool) -> list[tuple[str, float, Drawing]]:
    """(label, fraction of the inked length, prompt) of every cut of ``moved`` that leaves
    something to draw: each of ``fractions``, and with ``lifts`` the end of each stroke but
    the last."""
    out = []
    for f in fractions:
        prompt = moved.cut(float(f))
        if sum(len(s) for s in rest_of(moved, prompt)):
            out.append((f"{float(f):.0%}", float(f), prompt))
    if lifts:
        ends = np.cumsum(moved.stroke_lengths) / max(moved.arc_length, 1e-300)
        out += [(f"lift {i + 1}", float(ends[i]), _lift_prompt(moved, i)) for i in range(moved.n_strokes - 1)]
    return out


def _word_drawings(half: str) -> dict:
    """The pen-lift words of :mod:`p2a.datasets.compound_corpus` for ``half`` (alternately
    dev and test, in the corpus's order) as drawings of several strokes; none where the corpus
    has no ``word_drawing``."""
    try:
        from p2a.datasets.compound_corpus import PEN_LIFT_WORDS, word_drawing
    except ImportError:
        return {}
    words = PEN_LIFT_WORDS[0::2] if half == "dev" else PEN_LIFT_WORDS[1::2]
    drawings = {w: word_drawing(w) for w in words}
    return {w: d for w, d in drawings.items() if d.n_strokes >= 2}


def exact_cases(data, half: str, fractions=(0.3, 0.5, 0.7), lifts: bool = True, reference: int = 1,
                alphabets=None, limit: int | None = None, words: bool = True, rate: float = RATE,
                min_first: int = MIN_FIRST, seed: int = 0) -> list[StrokeCase]:
    """Exact copies: each character's template drawing (:func:`template_drawer`) of the
    ``half``'s alphabets (the first ``limit`` characters of each), and with ``words`` the
    half's pen-lift words, moved by a random similarity and cut (:func:`_cuts`)."""
    skills = []
    for alphabet in _alphabets(data, half, alphabets):
        for character in _characters(data, alphabet, limit):
            d = template_drawer(data, alphabet, character, reference, rate, min_first)
            if d is not None:
                skills.append(("omniglot", alphabet, character, d.drawer, drawing_of(d, rate)))
    if words:
        skills += [("word", "words", w, 0, d) for w, d in _word_drawings(half).items()]
    out = []
    for source, alphabet, character, drawer, demo in skills:
        moved, T = _moved(_rng(seed, "exact", alphabet, character, drawer), demo)
        for label, f, prompt in _cuts(moved, fractions, lifts):
            out.append(StrokeCase(f"{alphabet}/{character}/{drawer}/{label}", source, alphabet,
                                  character, drawer, drawer, label, f, prompt, rest_of(moved, prompt),
                                  demo, T))
    return out


def rendition_drawers(data, alphabet: str, character: str, template, k: int, rate: float = RATE,
                      min_first: int = MIN_FIRST) -> list:
    """K renditions of a character: ``template`` first, then the next drawers' drawings (from
    the template's drawer on, cyclically) with as many strokes and ``min_first`` samples in
    the first; fewer where the character has fewer."""
    out = [template]
    by = {d.drawer: d for d in data.drawings(alphabet=alphabet, character=character)}
    for j in range(1, 20):
        if len(out) == k:
            break
        d = by.get((template.drawer + j - 1) % 20 + 1)
        if d is not None and d.n_strokes == template.n_strokes and _fits(d, rate, min_first):
            out.append(d)
    return out


def _joined_cut(d, T: Similarity, prompt: Drawing, rate: float) -> np.ndarray:
    """The drawing ``d`` with its pen-up moves drawn in, moved by ``T`` and cut at the last
    inked sample of ``prompt`` (a cut of ``d`` moved by ``T``)."""
    path, pen = d.joined(rate, return_pen=True)
    return T.apply(path)[:int(np.flatnonzero(pen)[len(prompt) - 1]) + 1]


def people_cases(data, half: str, fractions=(0.3, 0.5, 0.7), reference: int = 1, k: int = 3,
                 drawers=None, alphabets=None, limit: int | None = None, same_strokes: bool = True,
                 rate: float = RATE, min_first: int = MIN_FIRST, seed: int = 0) -> list[StrokeCase]:
    """Cases of other drawers: per character its template drawing is the skill, and every
    drawer (``drawers``, default all) but its ``k`` renditions (:func:`rendition_drawers`)
    prompts with its own drawing — with ``same_strokes`` only a drawing of as many strokes —
    moved by a random similarity and cut at each of ``fractions``. ``case.reference`` is the
    template's drawer."""
    out = []
    for alphabet in _alphabets(data, half, alphabets):
        for character in _characters(data, alphabet, limit):
            tpl = template_drawer(data, alphabet, character, reference, rate, min_first)
            if tpl is None:
                continue
            taken = {r.drawer for r in rendition_drawers(data, alphabet, character, tpl, k, rate, min_first)}
            demo = drawing_of(tpl, rate)
            for d in data.drawings(alphabet=alphabet, character=character):
                skip = d.drawer in taken or drawers is not None and d.drawer not in drawers
                if skip or same_strokes and d.n_strokes != tpl.n_strokes:
                    continue
                moved, T = _moved(_rng(seed, "people", alphabet, character, tpl.drawer, d.drawer),
                                  drawing_of(d, rate))
                for label, f, prompt in _cuts(moved, fractions, False):
                    out.append(StrokeCase(f"{alphabet}/{character}/{tpl.drawer}-{d.drawer}/{label}",
                                          "omniglot", alphabet, character, tpl.drawer, d.drawer, label,
                                          f, prompt, rest_of(moved, prompt), demo, T,
                                          _joined_cut(d, T, prompt, rate)))
    return out


def case_renditions(data, case: StrokeCase, k: int, rate: float = RATE,
                    min_first: int = MIN_FIRST) -> list[Drawing]:
    """The ``k`` rendition drawings of ``case``'s skill (its template first), unmoved."""
    tpl = data.drawings(alphabet=case.alphabet, character=case.character, drawer=case.reference)[0]
    return [drawing_of(d, rate) for d in rendition_drawers(data, case.alphabet, case.character, tpl, k,
                                                           rate, min_first)]


def recognition_cases(data, half: str, fractions=(0.5, 0.9, 1.0), reference: int = 1, drawers=None,
                      alphabets=None, limit: int | None = None, rate: float = RATE,
                      min_first: int = MIN_FIRST, max_turn: float = np.pi / 12, seed: int = 0):
    """Per alphabet of the ``half``: ``(alphabet, templates, prompts)``: ``templates`` maps
    each character with a template drawing (:func:`template_drawer`) to it (an Omniglot
    drawing), ``prompts`` lists dicts (character, drawer, fraction, strokes — the drawer's
    n_strokes, prompt — a :class:`Drawing`, joined — the same cut of the drawing with its
    pen-up moves drawn in) of every other drawer's (``drawers``, default all) drawing, moved
    (turned by at most ``max_turn``) and cut at each of ``fractions`` (1.0: the whole
    drawing, the pen up)."""
    out = []
    for alphabet in _alphabets(data, half, alphabets):
        templates, prompts = {}, []
        for character in _characters(data, alphabet, limit):
            tpl = template_drawer(data, alphabet, character, reference, rate, min_first)
            if tpl is None:
                continue
            templates[character] = tpl
            for d in data.drawings(alphabet=alphabet, character=character):
                if d.drawer == tpl.drawer or drawers is not None and d.drawer not in drawers:
                    continue
                moved, T = _moved(_rng(seed, "recognition", alphabet, character, d.drawer),
                                  drawing_of(d, rate), max_turn)
                for f in fractions:
                    prompt = moved.cut(float(f))
                    prompts.append({"character": character, "drawer": d.drawer, "fraction": float(f),
                                    "strokes": d.n_strokes, "prompt": prompt,
                                    "joined": _joined_cut(d, T, prompt, rate)})
        out.append((alphabet, templates, prompts))
    return out


# --------------------------------------------------------------------------- metrics


def _nonempty(path: np.ndarray, at: np.ndarray) -> np.ndarray:
    """``path``, or the single point ``at`` where it is empty (a prediction that stays put)."""
    return path if len(path) else np.asarray(at, float)[None]


def stroke_error(anchor, truth, pred) -> tuple[float, bool]:
    """The stroke-by-stroke error of a predicted drawing (the module's *metrics*) and whether
    the stroke count is right: ``truth`` and ``pred`` are lists of strokes, the rest of the
    stroke being drawn first (compared with ``anchor``, the prompt's last sample, in front of
    both); where their counts differ, :func:`joined_error` instead. NaN where nothing of the
    truth has length."""
    from p2a.geometry.paths import path_length
    from p2a.metrics import shape_error

    anchor = np.asarray(anchor, float)
    if len(pred) != len(truth):
        return joined_error(anchor, truth, pred), False
    weights, errors = [], []
    for j, (t, p) in enumerate(zip(truth, pred)):
        if j == 0:
            t, p = np.vstack([anchor[None], t]), np.vstack([anchor[None], p])
        length = path_length(t) if len(t) > 1 else 0.0
        if length <= 0:
            continue   # a dot, or a rest of no length: no weight
        weights.append(length)
        errors.append(shape_error(t, _nonempty(p, t[0])))
    if not weights:
        return float("nan"), True
    return float(np.dot(weights, errors) / np.sum(weights)), True


def joined_error(anchor, truth, pred) -> float:
    """:func:`p2a.metrics.shape_error` of the predicted rest against the true rest, each one
    path: ``anchor`` (the prompt's last sample), then its strokes one after the other (a list
    of strokes, or one path whose pen-up moves are drawn in: the same curve); NaN where the
    true rest does not move (a dot drawn where the pen was lifted).

    >>> import numpy as np
    >>> a, b = np.array([[1.0, 0.0], [2.0, 0.0]]), np.array([[2.0, 1.0], [1.0, 1.0]])
    >>> joined_error([0.0, 0.0], [a, b], np.vstack([a, [2.0, 0.5], b]))
    0.0
    """
    from p2a.geometry.paths import path_length
    from p2a.metrics import shape_error

    anchor = np.asarray(anchor, float)[None]
    t = np.vstack([anchor, *truth]) if isinstance(truth, (list, tuple)) else np.vstack([anchor, truth])
    p = np.vstack([anchor, *pred]) if isinstance(pred, (list, tuple)) else np.vstack([anchor, pred])
    if path_length(t) <= 0:
        return float("nan")   # nothing left that moves: undefined
    return float(shape_error(t, p))


def _size(case: StrokeCase) -> float:
    pts = np.concatenate([case.prompt.points, *[s for s in case.truth if len(s)]])
    return float(np.linalg.norm(np.ptp(pts, axis=0))) or 1.0


def _failure(exc: Exception) -> str:
    text = str(exc).splitlines()[0] if str(exc) else ""
    return f"{type(exc).__name__}: {text}"


def _start_error(case: StrokeCase, pred_strokes) -> float:
    """Farthest a later stroke (after the one being drawn) starts from its true start, over
    the size of the whole drawing (its box's diagonal); 0 where there is none, NaN where the
    counts differ."""
    if len(pred_strokes) != len(case.truth):
        return float("nan")
    gaps = [np.linalg.norm(p[0] - t[0]) for t, p in zip(case.truth[1:], pred_strokes[1:]) if len(p)]
    return float(max(gaps, default=0.0)) / _size(case)


def _case_columns(case: StrokeCase) -> dict:
    return {"case": case.case_id, "source": case.source, "alphabet": case.alphabet,
            "character": case.character, "reference": case.reference, "drawer": case.drawer,
            "cut": case.cut, "fraction": case.fraction, "lift": case.prompt.lifted,
            "skill_strokes": case.demo.n_strokes, "prompt_strokes": case.prompt.n_strokes,
            "strokes_true": len(case.truth)}


def exact_row(model, case: StrokeCase) -> dict:
    """One row of a case: ``model`` (fitted on ``case.demo``; an exception raised while
    fitting it, to record) predicts the rest of ``case.prompt``; the stroke-by-stroke error
    (``shape_error``), the joined one (``joined_error``), the stroke count (``strokes_pred``,
    ``strokes_right``), ``start_error``; an ``error`` column (empty where none): a failed
    case has NaN errors and a wrong stroke count."""
    row = {**_case_columns(case), "strokes_pred": -1, "strokes_right": False, "shape_error": float("nan"),
           "joined_error": float("nan"), "start_error": float("nan"), "error": ""}
    anchor = case.prompt.strokes[-1][-1]
    try:
        if isinstance(model, Exception):
            raise model
        pred = model.predict(case.prompt)
        strokes = pred.strokes
        err, right = stroke_error(anchor, case.truth, strokes)
        row.update(strokes_pred=len(strokes), strokes_right=right, shape_error=err,
                   joined_error=joined_error(anchor, list(case.truth), list(strokes)),
                   start_error=_start_error(case, strokes), steps=pred.steps,
                   stop_reason=pred.stop_reason, fits=pred.fits, misfit=pred.misfit,
                   strokes_left=pred.info.get("strokes_left"))
    except Exception as exc:   # recorded in the row, never hidden, never a correct case
        row["error"] = _failure(exc)
    return row


def people_rows(models: dict, case: StrokeCase) -> list[dict]:
    """One row per method of ``models`` (name -> a fitted predictor, or the exception its fit
    raised): the joined error of its prediction (``shape_error``, :func:`joined_error`); a
    predictor whose name starts with ``replay`` is prompted by ``case.joined_prompt`` (the
    pen-up moves drawn in), any other by the prompt drawing, and its stroke count is kept."""
    rows = []
    anchor = case.prompt.strokes[-1][-1]
    for name, model in models.items():
        row = {"method": name, **_case_columns(case), "shape_error": float("nan"), "strokes_pred": -1,
               "strokes_right": False, "error": ""}
        try:
            if isinstance(model, Exception):
                raise model
            joined = name.startswith("replay")
            pred = model.predict(case.joined_prompt if joined else case.prompt)
            row.update(shape_error=joined_error(anchor, list(case.truth), pred.positions),
                       steps=pred.steps, stop_reason=pred.stop_reason)
            if not joined:
                row.update(strokes_pred=len(pred.strokes), strokes_right=len(pred.strokes) == len(case.truth))
        except Exception as exc:
            row["error"] = _failure(exc)
        rows.append(row)
    return rows


# --------------------------------------------------------------------------- summaries


def _errors_of(part: list[dict], key: str = "shape_error") -> np.ndarray:
    """``key`` of each row, +inf for a failed one (it counts as the worst), NaN rows (nothing
    of the rest had length) left out."""
    e = np.array([np.inf if r.get("error") else r[key] for r in part], float)
    return e[~np.isnan(e)]


def _stats(e: np.ndarray) -> dict:
    return {"median": float(np.median(e)) if len(e) else float("nan"),
            "p90": float(np.quantile(e, 0.9, method="higher")) if len(e) else float("nan"),
            "worst": float(e.max()) if len(e) else float("nan")}


#: the exact-copy goals: median and worst stroke-by-stroke error, share of right stroke counts
EXACT_GOALS = {"median": 0.001, "worst": 0.01, "strokes_right": 0.99}


def summarise_exact(rows: list[dict]) -> list[dict]:
    """Per group (all cases, each source, each fractional cut, the cuts at a lift): cases,
    failed cases, median / p90 / worst stroke-by-stroke error (a failed case counts as
    infinite), the share with the stroke count right (a failed case: wrong) and whether each
    goal of :data:`EXACT_GOALS` is met.

    >>> rows = [{"source": "omniglot", "cut": c, "lift": c.startswith("lift"), "shape_error": e,
    ...          "strokes_right": True, "error": ""} for c, e in (("30%", 0.0), ("lift 1", 0.02))]
    >>> [(s["group"], s["worst"], s["goals_met"]) for s in summarise_exact(rows)][:2]
    [('all', 0.02, False), ('omniglot', 0.02, False)]
    """
    groups = {"all": rows}
    for r in rows:
        groups.setdefault(r["source"], []).append(r)
    for r in rows:
        groups.setdefault("lifts" if r["lift"] and r["cut"].startswith("lift") else f"cut {r['cut']}",
                          []).append(r)
    out = []
    for name, part in groups.items():
        s = {"group": name, "cases": len(part), "errors": sum(bool(r.get("error")) for r in part),
             **_stats(_errors_of(part)),
             "strokes_right": float(np.mean([bool(r["strokes_right"]) and not r.get("error")
                                             for r in part]))}
        s["goals_met"] = bool(s["median"] <= EXACT_GOALS["median"] and s["worst"] <= EXACT_GOALS["worst"]
                              and s["strokes_right"] >= EXACT_GOALS["strokes_right"])
        out.append(s)
    return out


#: the people goals: K = 1 against replay, K = 3 against K = 1 (ratios of medians)
PEOPLE_GOALS = {"k1_vs_replay": 0.8, "k3_vs_k1": 0.7}
#: the methods each goal compares: (numerator, denominator)
PEOPLE_RATIOS = {"k1_vs_replay": ("geogp_k1", "replay"), "k3_vs_k1": ("geogp_k3", "geogp_k1")}


def _people_errors(rows: list[dict], f: float) -> dict:
    """case -> method -> joined error (+inf for a failed case) at fraction ``f``; a case
    whose rest does not move (NaN: only a dot is left) is left out."""
    by = {}
    for r in rows:
        if r["fraction"] == f:
            by.setdefault(r["case"], {})[r["method"]] = np.inf if r.get("error") else r["shape_error"]
    return {c: m for c, m in by.items() if not any(np.isnan(v) for v in m.values())}


def summarise_people(rows: list[dict]) -> list[dict]:
    """Per fraction: cases; per method its cases, failed ones and median joined error (a
    failure counts as infinite); per goal of :data:`PEOPLE_GOALS` (:data:`PEOPLE_RATIOS`), on
    the cases both its methods have, the ratio of their medians, the share of cases the first
    wins and whether the goal is met.

    >>> rows = [{"method": m, "case": c, "fraction": 0.5, "shape_error": e, "error": ""}
    ...         for c in "ab" for m, e in (("geogp_k1", 0.1), ("replay", 0.2))]
    >>> s = summarise_people(rows)[0]
    >>> s["k1_vs_replay"], s["goal_k1_vs_replay"], "k3_vs_k1" in s
    (0.5, True, False)
    """
    methods = list(dict.fromkeys(r["method"] for r in rows))
    out = []
    for f in sorted({r["fraction"] for r in rows}):
        by = _people_errors(rows, f)
        s = {"fraction": f, "cases": len(by)}
        for m in methods:
            e = np.array([v[m] for v in by.values() if m in v], float)
            s[f"cases_{m}"] = len(e)
            s[f"errors_{m}"] = int(np.isinf(e).sum())
            s[f"median_{m}"] = float(np.median(e)) if len(e) else float("nan")
        for key, (a, b) in PEOPLE_RATIOS.items():
            pairs = np.array([(v[a], v[b]) for v in by.values() if a in v and b in v], float)
            if not len(pairs):
                continue
            med = np.median(pairs, axis=0)
            s[f"paired_{key}"] = len(pairs)
            s[key] = float(med[0] / max(med[1], 1e-300))
            s[f"wins_{key}"] = float(np.mean(pairs[:, 0] < pairs[:, 1]))
            s[f"goal_{key}"] = bool(s[key] <= PEOPLE_GOALS[key])
        out.append(s)
    return out


#: the recognition goal: top-1 accuracy of the drawings' library
RECOGNITION_GOAL = 0.9


def summarise_recognition(rows: list[dict]) -> list[dict]:
    """Per (method, fraction): prompts, failed ones, top-1 and the shares committed correct /
    wrong, unknown, ambiguous over all prompts (a failed prompt is none of them: never
    correct), top-1 over the prompts drawn with as many strokes as the template
    (``top1_same``), and whether top-1 meets :data:`RECOGNITION_GOAL`."""
    out = []
    for method, f in dict.fromkeys((r["method"], r["fraction"]) for r in rows):
        part = [r for r in rows if (r["method"], r["fraction"]) == (method, f)]
        s = {"method": method, "fraction": f, "prompts": len(part),
             "errors": sum(bool(r.get("error")) for r in part)}
        for key in ("top1", "correct", "wrong", "unknown", "ambiguous"):
            s[key] = float(np.mean([bool(r.get(key)) and not r.get("error") for r in part]))
        same = [r for r in part if r.get("strokes") == r.get("template_strokes")]
        s["top1_same"] = float(np.mean([bool(r.get("top1")) and not r.get("error") for r in same])) \
            if same else float("nan")
        s["goal"] = bool(s["top1"] >= RECOGNITION_GOAL)
        out.append(s)
    return out
