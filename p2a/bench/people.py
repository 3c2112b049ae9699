"""Other people at their own pace: the Omniglot and pace protocols of ``python -m experiments.people``.

Omniglot (:mod:`p2a.datasets.omniglot`) has every character drawn once by 20 people. A skill is
one person's drawing (the *reference* drawer); its prompts are *other* people's drawings of
the same character, moved by a random similarity and cut at a fraction of their arc length:

- :func:`prediction_cases`: single-stroke characters (the reference's drawing and the
  prompter's both one stroke), for the continuation and its tube; K ≥ 2 renditions come from
  further drawers (:func:`rendition_demos`).
- :func:`recognition_cases`: every character of an alphabet, a library per alphabet, its
  multi-stroke drawings joined into one path (each pen-up move drawn in as a straight
  segment, :meth:`~p2a.datasets.omniglot.OmniglotDrawing.joined`) until p2a has pen lifts.
  Prompts are turned by at most ``max_turn`` (people write upright; a library's recognition
  is fully rotation invariant, see docs/people.md).
- :func:`pace_cases`: a demonstration itself re-timed (drawn 0.25× … 4× as fast, or at a
  pace that changes along the stroke), moved and cut — the pace goal.

Randomness is a pure function of the seed and the case's names, as in :mod:`p2a.bench.cases`.

    >>> from p2a.datasets.omniglot import load_omniglot
    >>> cases = prediction_cases(load_omniglot(), "dev", fractions=[0.5], drawers=[2],
    ...                          alphabets=["Latin"])
    >>> len(cases) > 0, cases[0].prompt.shape[1], cases[0].reference
    (True, 2, 1)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from p2a.bench.cases import _rng, cut_index, random_similarity
from p2a.geometry.paths import arc_length
from p2a.geometry.similarity import Similarity

__all__ = ["PersonCase", "prediction_cases", "recognition_cases", "rendition_demos", "pace_cases",
           "split_characters",
           "retimed", "recognition_rows", "summarise_recognition", "pace_rows", "summarise_pace"]

#: the model's rate (samples per second) the drawings are resampled to
RATE = 20.0


@dataclass(frozen=True)
class PersonCase:
    """One prompt from another person: ``prompt`` (k, 2) and ``truth`` (H, 2) in the prompt's
    frame (``truth`` starts after the prompt's last sample); ``demo`` the reference drawer's
    drawing (unmoved), the skill's demonstration; ``similarity`` what moved the prompter's drawing."""

    case_id: str
    alphabet: str
    character: str
    half: str
    reference: int
    drawer: int
    fraction: float
    prompt: np.ndarray = field(repr=False)
    truth: np.ndarray = field(repr=False)
    demo: np.ndarray = field(repr=False)
    similarity: Similarity = field(repr=False)


def _alphabets(data, half: str, alphabets=None) -> list[str]:
    names = [a for a in data.alphabets if half == "all" or data.drawings(alphabet=a)[0].half == half]
    return names if alphabets is None else [a for a in names if a in set(alphabets)]


def _drawing(data, alphabet, character, drawer):
    found = data.drawings(alphabet=alphabet, character=character, drawer=drawer)
    return found[0] if found else None


def prediction_cases(data, half: str, fractions=(0.3, 0.5, 0.7), reference: int = 1, drawers=None,
                     alphabets=None, rate: float = RATE, min_demo: int = 15, seed: int = 0,
                     max_turn: float = np.pi) -> list[PersonCase]:
    """Cases of single-stroke characters of the ``half``'s alphabets: the ``reference``
    drawer's drawing is the demonstration (at least ``min_demo`` samples at ``rate``), every
    other drawer's (``drawers``, default all) single-stroke drawing of it a target, moved by a
    random similarity (turned by up to ``max_turn``) and cut at each of ``fractions``."""
    out = []
    for alphabet in _alphabets(data, half, alphabets):
        for character in data.characters(alphabet):
            ref = _drawing(data, alphabet, character, reference)
            if ref is None or ref.n_strokes != 1:
                continue
            demo = ref.strokes(rate)[0]
            if len(demo) < min_demo:
                continue
            for d in data.drawings(alphabet=alphabet, character=character):
                skip = d.drawer == reference or d.n_strokes != 1
                if skip or drawers is not None and d.drawer not in drawers:
                    continue
                target = d.strokes(rate)[0]
                rng = _rng(seed, alphabet, character, reference, d.drawer)
                T = _similarity(rng, max_turn)
                moved = T.apply(target)
                for f in fractions:
                    try:
                        k = cut_index(moved, f, 3)
                    except ValueError:   # too short to leave a rest
                        continue
                    out.append(PersonCase(f"{alphabet}/{character}/{reference}-{d.drawer}/{f:g}",
                                          alphabet, character, d.half, reference, d.drawer, float(f),
                                          moved[:k], moved[k:], demo, T))
    return out


def _similarity(rng, max_turn: float) -> Similarity:
    T = random_similarity(rng, 2, rotate=False)
    turn = float(rng.uniform(-max_turn, max_turn))
    return Similarity(T.scale, turn, T.translation)


def rendition_demos(data, case: PersonCase, k: int, rate: float = RATE, min_demo: int = 15) -> list:
    """K single-stroke renditions for ``case``'s skill: its demonstration first, then the drawings
    of the next drawers after the reference (cyclically, skipping the case's prompter and
    drawings that are not one stroke of ``min_demo`` samples); fewer if the character has fewer."""
    out = [case.demo]
    order = [(case.reference + j - 1) % 20 + 1 for j in range(1, 20)]
    for drawer in order:
        if len(out) == k:
            break
        d = _drawing(data, case.alphabet, case.character, drawer)
        if drawer == case.drawer or d is None or d.n_strokes != 1:
            continue
        stroke = d.strokes(rate)[0]
        if len(stroke) >= min_demo:
            out.append(stroke)
    return out


def _templates(data, alphabet, character, first: int, k: int, rate: float, min_demo: int):
    """The drawers of K renditions of a character: from drawer ``first`` on (cyclically), the
    first k whose joined drawing has at least ``min_demo`` samples at ``rate``."""
    out = {}
    for j in range(20):
        d = _drawing(data, alphabet, character, (first + j - 1) % 20 + 1)
        if d is not None and len(d.joined(rate)) >= min_demo:
            out[d.drawer] = d.joined(rate)
        if len(out) == k:
            break
    return out


def recognition_cases(data, half: str, fractions=(0.5, 0.9, 1.0), first: int = 1, k: int = 1,
                      drawers=None, alphabets=None, rate: float = RATE, seed: int = 0,
                      max_turn: float = np.pi / 12, min_demo: int = 15):
    """Per alphabet of the ``half``: ``(alphabet, skills, prompts)`` where ``skills`` maps each
    character to k renditions (joined drawings of at least ``min_demo`` samples, from drawer
    ``first`` on, :func:`_templates`) and ``prompts`` lists dicts (character, drawer, fraction,
    prompt) of every other drawer's (``drawers``, default all) joined drawing, moved (turned by
    up to ``max_turn``) and cut at each of ``fractions`` of its arc length (1.0: the whole
    drawing)."""
    out = []
    for alphabet in _alphabets(data, half, alphabets):
        skills, prompts = {}, []
        for character in data.characters(alphabet):
            chosen = _templates(data, alphabet, character, first, k, rate, min_demo)
            skills[character] = list(chosen.values())
            for d in data.drawings(alphabet=alphabet, character=character):
                if d.drawer in chosen or drawers is not None and d.drawer not in drawers:
                    continue
                rng = _rng(seed, "recognition", alphabet, character, d.drawer)
                moved = _similarity(rng, max_turn).apply(d.joined(rate))
                for f in fractions:
                    n = len(moved) if f >= 1.0 else cut_index_or_end(moved, f)
                    prompts.append({"character": character, "drawer": d.drawer, "fraction": float(f),
                                    "prompt": moved[:n]})
        out.append((alphabet, skills, prompts))
    return out


def split_characters(characters: list) -> tuple[list, list]:
    """An alphabet's characters in two: every other one known (in a library), the rest
    absent (left out of it)."""
    return list(characters[0::2]), list(characters[1::2])


def cut_index_or_end(points: np.ndarray, fraction: float) -> int:
    """Prompt samples up to ``fraction`` of ``points``' arc length (at least 3, at most all)."""
    s = arc_length(points)
    return min(max(int(np.searchsorted(s, fraction * s[-1])) + 1, 3), len(points))


def recognition_rows(classify, alphabet: str, prompts: list[dict], absent=()) -> list[dict]:
    """One row per prompt: ``classify(prompt)`` -> an object with ``best`` and, for a
    :class:`~p2a.skills.library.Classification`, ``committed`` / ``unknown`` / ``ambiguous``
    (a recogniser without them — $1, $P — always commits its best). ``absent``: characters left
    out of the library (their prompts can only be wrong or unknown)."""
    rows = []
    for p in prompts:
        try:
            c = classify(p["prompt"])
        except ValueError as exc:   # reported, never hidden
            rows.append({"alphabet": alphabet, "character": p["character"], "fraction": p["fraction"],
                         "error": str(exc).splitlines()[0]})
            continue
        committed = bool(getattr(c, "committed", True))
        skill = getattr(c, "skill", c.best)
        rows.append({"alphabet": alphabet, "character": p["character"], "drawer": p["drawer"],
                     "fraction": p["fraction"], "absent": p["character"] in absent,
                     "samples": len(p["prompt"]), "best": c.best, "top1": c.best == p["character"],
                     "correct": committed and skill == p["character"],
                     "wrong": committed and skill is not None and skill != p["character"],
                     "unknown": bool(getattr(c, "unknown", False)),
                     "ambiguous": bool(getattr(c, "ambiguous", False)), "error": ""})
    return rows


def summarise_recognition(rows: list[dict]) -> list[dict]:
    """Per (method, fraction, absent): prompts, top-1 and the shares committed correct / wrong,
    unknown, ambiguous, and errors."""
    out = []
    keys = sorted({(r["method"], r["fraction"], bool(r.get("absent", False))) for r in rows})
    for method, f, absent in keys:
        part = [r for r in rows if (r["method"], r["fraction"], bool(r.get("absent", False)))
                == (method, f, absent)]
        ok = [r for r in part if not r.get("error")]
        row = {"method": method, "fraction": f, "absent": absent, "prompts": len(part),
               "errors": len(part) - len(ok)}
        for key in ("top1", "correct", "wrong", "unknown", "ambiguous"):
            row[key] = float(np.mean([bool(r[key]) for r in ok])) if ok else float("nan")
        out.append(row)
    return out


def retimed(points: np.ndarray, pace, *, varying: bool = False) -> np.ndarray:
    """``points`` (T, d) drawn ``pace`` times as fast: sampled at demo times 0, p, 2p, …
    (linear interpolation). With ``varying`` the pace changes along the stroke, from
    ``pace`` / 2 to 2 ``pace`` (a time reparametrisation that is not a constant factor).

    >>> line = np.c_[np.arange(5.0), np.zeros(5)]
    >>> retimed(line, 2.0)[:, 0].tolist(), retimed(line, 0.5).shape
    ([0.0, 2.0, 4.0], (9, 2))
    """
    pace = float(pace)
    if not pace > 0:
        raise ValueError(f"pace must be > 0, got {pace!r}")
    n = len(points) - 1
    if varying:   # speed p(u) = pace · 2^(2u − 1) over the share u of demo time
        u = np.linspace(0.0, 1.0, 4 * n + 1)
        speed = pace * 2.0 ** (2.0 * u - 1.0)
        t_of_u = np.concatenate([[0.0], np.cumsum(np.diff(u) * n / (0.5 * (speed[1:] + speed[:-1])))])
        times = np.interp(np.arange(0.0, t_of_u[-1] + 1e-9), t_of_u, u * n)
    else:
        times = np.arange(0.0, n + 1e-9, pace)
    idx = np.arange(len(points))
    return np.stack([np.interp(times, idx, points[:, j]) for j in range(points.shape[1])], axis=1)


def pace_cases(demos: dict, paces=(0.25, 0.33, 0.5, 2.0, 3.0, 4.0), fractions=(0.5, 0.9), seed: int = 0,
               varying: bool = True) -> list[dict]:
    """Each demonstration (``demos``: name -> (T, d)) re-timed to each pace (and, with
    ``varying``, at a pace changing 4× along it), moved by a random similarity and cut at each
    fraction of its arc length: dicts of name, pace ("1→4" style label for a varying one),
    fraction, prompt, truth (the rest, in the prompt's frame)."""
    out = []
    labels = [(p, False, f"{p:g}") for p in paces] + ([(1.0, True, "0.5→2")] if varying else [])
    for name, demo in demos.items():
        for pace, vary, label in labels:
            T = random_similarity(_rng(seed, "pace", name, label), demo.shape[1])
            moved = T.apply(retimed(demo, pace, varying=vary))
            for f in fractions:
                k = cut_index_or_end(moved, f)
                if k >= len(moved) - 1:
                    continue
                out.append({"name": name, "pace": label, "fraction": float(f),
                            "prompt": moved[:k], "truth": moved[k:]})
    return out


def pace_rows(library, cases: list[dict]) -> list[dict]:
    """Per pace case: whether ``library`` committed to its own skill, and the completion's
    shape error of the rest (NaN when it did not commit or predicted nothing)."""
    from p2a.metrics import shape_error
    from p2a.skills.library import UnknownPrompt

    rows = []
    for case in cases:
        try:    # one classification: complete's own
            _, pred = library.complete(case["prompt"])
            c = pred.info["classification"]
        except UnknownPrompt as exc:
            pred, c = None, exc.classification
        row = {"name": case["name"], "pace": case["pace"], "fraction": case["fraction"],
               "committed": c.committed and c.skill == case["name"], "best": c.best,
               "unknown": c.unknown, "ambiguous": c.ambiguous, "shape_error": float("nan")}
        if row["committed"]:
            if pred.steps:
                row["shape_error"] = float(shape_error(case["truth"], pred.positions))
            row["stop_reason"] = pred.stop_reason
        rows.append(row)
    return rows


def summarise_pace(rows: list[dict]) -> list[dict]:
    """Per pace: cases, the share committed to the right skill, median and worst shape error."""
    out = []
    for pace in dict.fromkeys(r["pace"] for r in rows):
        part = [r for r in rows if r["pace"] == pace]
        err = np.array([r["shape_error"] for r in part if np.isfinite(r["shape_error"])])
        out.append({"pace": pace, "cases": len(part),
                    "committed": float(np.mean([r["committed"] for r in part])),
                    "median_shape_error": float(np.median(err)) if len(err) else float("nan"),
                    "max_shape_error": float(err.max()) if len(err) else float("nan")})
    return out


def plot_examples(examples: list[tuple], path) -> None:
    """A grid of example cases: each ``(case, {method: prediction})`` drawn as the prompt
    (black), the rest the prompter drew (grey, dashed) and each method's continuation."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    cols = min(len(examples), 4)
    rows = int(np.ceil(len(examples) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    for ax, (case, preds) in zip(axes.ravel(), examples):
        ax.plot(*case.prompt.T, "k", lw=2)
        ax.plot(*np.vstack([case.prompt[-1:], case.truth]).T, color="0.6", ls="--", lw=1.5)
        for (name, pred), colour in zip(preds.items(), ("tab:red", "tab:blue", "tab:green")):
            if pred.steps:
                ax.plot(*np.vstack([case.prompt[-1:], pred.positions]).T, color=colour, lw=1.2,
                        label=f"{name} ({pred.stop_reason})")
        ax.set_title(f"{case.alphabet[:12]} {case.character[-2:]}, drawer {case.drawer}, "
                     f"f = {case.fraction:g}", fontsize=8)
        ax.legend(fontsize=6, loc="best")
        ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
