"""Learning from use: a takeover run that the operator finished themselves adds the trace they
drew as another rendition of the skill, and the skill is saved.

Only what the person drew is learned. A run the robot completed, or one it took over even in
part, adds nothing: its ink holds the skill's own prediction, and learning it would teach the
skill itself. The operator finished a run when

* passive, spatial: the link reported the operator's "finished" messages and nobody took over
  (``stop_reason`` ``operator finished``);
* active: the library was committed to a skill at the release and its prediction held nothing
  more to draw, so the arm drew nothing (the hand had drawn the whole skill).

The trace is the measured prompt (:attr:`TakeoverResult.prompt <p2a.sim.takeover.report.TakeoverResult>`):
the pen samples taken while the operator drew, on the model's sampling step. The checkpoint is
the scenario's model with the new rendition — a :class:`~p2a.GeoGP` (passive, spatial; what
``scenario.checkpoint`` of the passive scenario loads) or a :class:`~p2a.SkillLibrary`
(active) — written atomically, so a failed save keeps the old file.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np

__all__ = ["learnable", "learn_from_run"]


def learnable(result) -> tuple[str | None, str]:
    """The skill a run's trace would be learned as (None: not learnable) and why, in a few
    words.

    >>> from types import SimpleNamespace as Run
    >>> learnable(Run(metrics={"scenario": "passive", "stop_reason": "truncated",
    ...                        "executed_samples": 5}))
    (None, 'the robot drew part of it')
    >>> learnable(Run(metrics={"scenario": "passive", "stop_reason": "operator finished"}))
    ('demo', 'the operator finished it')
    """
    m = result.metrics
    if m.get("outcome") == "aborted" or m.get("stop_reason") == "reflex":
        return None, "the run was aborted"
    if m.get("executed_samples"):
        return None, "the robot drew part of it"
    if m.get("scenario") == "active":
        if not m.get("skill") or m.get("prediction_samples") != 0:
            return None, "the operator let go before the end of the skill"
        return m["skill"], "the operator drew the whole skill"
    if m.get("stop_reason") != "operator finished":
        return None, "the operator did not finish it"
    return "demo", "the operator finished it"


def learn_from_run(result, path) -> dict:
    """Learn ``result``'s trace if the operator finished the run themselves (see the module)
    and save the model with it to ``path``; nothing is written otherwise. Returns the metrics
    that say what was learned: ``learned_rendition``, ``learned_skill``, ``renditions`` (the
    skill's count after the run), ``learn_checkpoint`` (None when nothing was written) and
    ``learn_reason``."""
    model = result.extra.get("model")
    skill, why = learnable(result)
    out = dict(learned_rendition=False, learned_skill=skill, renditions=None,
               learn_checkpoint=None, learn_reason=why)
    if model is None:
        out.update(learned_skill=None, learn_reason="no model was fitted")
        return out
    from p2a.skills.library import SkillLibrary

    library = isinstance(model, SkillLibrary)
    if skill is None:
        if library and result.metrics.get("skill") in model:
            out["renditions"] = model.renditions(result.metrics["skill"])
        elif not library:
            out["renditions"] = len(model.renditions)
        return out
    trace = np.asarray(result.prompt, dtype=np.float64)
    try:
        if library:
            k = model.learn(skill, trace)
        else:
            model = copy.copy(model).learn(trace)    # the fitted renditions kept as they are
            k = len(model.renditions)
    except ValueError as e:          # e.g. a trace too short to fit
        out.update(learned_skill=None, learn_reason=f"the trace could not be learned ({e})")
        return out
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(path)
    result.extra["model"] = model
    out.update(learned_rendition=True, renditions=k, learn_checkpoint=str(path))
    return out
