"""The model side of the GUI: classify a prompt, complete it, and run the comparison overlays.

No matplotlib here, so this part is testable on its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Completion:
    """Everything the board shows for one prompt.

    ``prompt`` (k, 2): the prompt's samples, its strokes one after another; ``drawing`` the
    prompt as a :class:`~p2a.drawing.Drawing` when it has several strokes (else None);
    ``skill`` the recognised skill; ``classification`` the library's Classification
    (``.probabilities``, ``.ambiguous``); ``prediction`` GeoGP's Prediction; ``baseline`` /
    ``replay`` the CartesianGP / ProcrustesReplay predictions when asked for; ``seconds``
    the wall time it took.
    """

    prompt: np.ndarray
    skill: str
    classification: object
    prediction: object
    baseline: object | None = None
    replay: object | None = None
    seconds: float = 0.0
    notes: list[str] = field(default_factory=list)
    drawing: object | None = None

    @property
    def path(self) -> np.ndarray:
        """The completion drawn from the prompt's last sample, ``(H + 1, 2)``: all of it
        for a one-stroke prediction, else its first piece of ink (:attr:`pieces`)."""
        return self.pieces[0][0]

    @property
    def pieces(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """The completion stroke by stroke: the ink (each ``(n, 2)``, the first one starting
        at the prompt's last sample) and the pen-up moves between them (each ``(2, 2)``).

        A prediction's ``strokes`` are the rest of the prompt's last stroke (empty when the
        prompt ended at a lift), then each remaining stroke; one without ``strokes`` is one
        stroke, ``positions``.

        >>> from types import SimpleNamespace as NS
        >>> pred = NS(positions=np.zeros((3, 2)), strokes=(np.zeros((0, 2)), np.ones((3, 2))))
        >>> ink, travel = Completion(np.zeros((4, 2)), "k", None, pred).pieces
        >>> [len(i) for i in ink], travel[0].tolist()
        ([1, 3], [[0.0, 0.0], [1.0, 1.0]])
        """
        pred = self.prediction
        strokes = getattr(pred, "strokes", None)
        strokes = [pred.positions] if strokes is None or len(strokes) == 0 else list(strokes)
        strokes = [np.asarray(s, dtype=np.float64).reshape(-1, self.prompt.shape[1]) for s in strokes]
        ink = [np.vstack([self.prompt[-1:], strokes[0]])]
        travel = []
        for s in strokes[1:]:
            if len(s):
                travel.append(np.vstack([ink[-1][-1:], s[:1]]))
                ink.append(s)
        return ink, travel


class Completer:
    """Wraps a SkillLibrary for the GUI.

    ``complete(prompt, max_steps, baseline=..., replay=...)`` returns a :class:`Completion` or
    raises ``ValueError`` with a message fit for the status line: for a prompt the library's
    open-set rule finds no skill for, :class:`~p2a.skills.library.UnknownPrompt` saying
    "unknown" and carrying the classification (nothing is completed). Baseline models are
    fitted lazily per skill and cached until the skill's demo changes.
    """

    def __init__(self, library, *, min_prompt: int = 4, baseline_window: int = 10):
        self.library = library
        self.min_prompt = int(min_prompt)
        self.baseline_window = int(baseline_window)
        self._cache: dict[tuple[str, str], tuple[int, object]] = {}

    # ------------------------------------------------------------------ helpers
    def required_prompt(self) -> int:
        """Fewest prompt samples any skill's model accepts (at least ``min_prompt``)."""
        return max([self.min_prompt] + [self.library[n].min_prompt for n in self.names])

    @property
    def names(self) -> list[str]:
        return [] if self.library is None else list(self.library.names)

    def skill_model(self, name: str):
        """The fitted GeoGP of skill ``name`` (None if unknown)."""
        try:
            return self.library[name]
        except (KeyError, ValueError):
            return None

    def scale_for(self, prompt) -> float | None:
        """The scale (prompt / demo) the best-matching skill's alignment finds, or None."""
        if not self.names:
            return None
        cls = self.library.classify(prompt)
        scale = float(cls.alignments[cls.best].transform.scale)
        return scale if np.isfinite(scale) else None

    def forget(self, name: str | None = None) -> None:
        """Drop cached baseline fits (of one skill, or all)."""
        for key in [k for k in self._cache if name is None or k[0] == name]:
            del self._cache[key]

    def _fitted(self, kind: str, name: str, demo: np.ndarray):
        from p2a.predictors.cartesian_gp import CartesianGP
        from p2a.predictors.replay import ProcrustesReplay

        key = (name, kind)
        stamp = hash(np.asarray(demo).tobytes())
        hit = self._cache.get(key)
        if hit is not None and hit[0] == stamp:
            return hit[1]
        model = CartesianGP(window=self.baseline_window) if kind == "baseline" else ProcrustesReplay()
        model.fit(demo)
        self._cache[key] = (stamp, model)
        return model

    # ------------------------------------------------------------------ the work
    def complete(self, prompt, max_steps=None, *, demos=None, baseline=False, replay=False):
        """Classify and complete ``prompt``: ``(k, 2)``, or a Drawing of several strokes.

        ``demos``: skill name -> demonstration, needed for the overlays (which take one
        stroke: a prompt or demo of several gets a note instead).
        """
        import time

        from p2a.drawing import Drawing

        t0 = time.perf_counter()
        if not self.names:
            raise ValueError("nothing trained yet: draw a demo (left mouse) and press t")
        drawing = prompt if isinstance(prompt, Drawing) else None
        prompt = drawing if drawing is not None else np.asarray(prompt, dtype=np.float64)
        need = self.required_prompt()
        if len(prompt) < need:
            raise ValueError(f"prompt too short: {len(prompt)} of {need} samples, keep drawing")
        from p2a.skills.library import UnknownPrompt

        try:
            skill, pred = self.library.complete(prompt, max_steps=max_steps)  # classifies once
        except UnknownPrompt as exc:   # a shape the library does not hold: not completed
            raise UnknownPrompt(f"unknown: no skill fits the prompt well enough (best fit "
                                f"{exc.classification.best!r}); keep drawing or teach it",
                                exc.classification) from None
        points = drawing.points if drawing is not None else prompt
        out = Completion(points, skill, pred.info["classification"], pred, drawing=drawing)
        if not out.classification.committed:     # shown as a best guess, not a decision
            top = sorted(out.classification.probabilities.items(), key=lambda kv: -kv[1])[:2]
            out.notes.append("not committed (ambiguous: " + ", ".join(f"{n} {p:.2f}" for n, p in top)
                             + "): keep drawing")
        demo = None if demos is None else demos.get(skill)
        if demo is not None and (baseline or replay):
            self._overlays(out, demo, baseline, replay)
        out.seconds = time.perf_counter() - t0
        return out

    def _overlays(self, out: Completion, demo, baseline: bool, replay: bool) -> None:
        """The baseline / replay predictions of ``out``'s prompt (one-stroke drawings only)."""
        if out.drawing is not None or not isinstance(demo, np.ndarray):
            out.notes.append("baseline / replay: one-stroke drawings only")
            return
        horizon = max(len(out.prediction.positions), 1)
        for kind, wanted in (("baseline", baseline), ("replay", replay)):
            if not wanted:
                continue
            try:
                model = self._fitted(kind, out.skill, demo)
                pred = (model.predict(out.prompt, max_steps=horizon) if kind == "baseline"
                        else model.predict(out.prompt))
            except ValueError as exc:
                out.notes.append(f"{kind}: {exc}")
                continue
            setattr(out, kind, pred)
