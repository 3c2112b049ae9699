"""What every predictor is (:class:`Predictor`), and what the multi-demonstration peers share:
checked renditions and the replay peer's alignment settings.
"""

from __future__ import annotations

import dataclasses
from typing import Protocol, runtime_checkable

import numpy as np

from p2a.model.presets import PRESETS
from p2a.prediction import Prediction
from p2a.validation import as_trajectory, require_moving

#: The replay peer's alignment settings: GeoGP's default tempo prior and coarse pass
#: (:data:`~p2a.model.presets.PRESETS` ``["default"]``), so the two differ only in what follows
#: the alignment.
REPLAY_SETTINGS = {key: PRESETS["default"]["alignment"].get(key, default)
                   for key, default in (("pace_range", None), ("pace_weight", 0.0),
                                        ("tempo_range", None), ("tempo_factor", 2.0),
                                        ("relative_pace", None), ("coarse_points", None))}
def as_renditions(renditions, min_len: int = 3) -> list[np.ndarray]:
    """K renditions as a list of float (T_k, d) arrays of one d, or ``ValueError`` naming the
    rendition at fault. One (T, d) array (or a (K, T, d) array) is accepted too.

    >>> [r.shape for r in as_renditions(np.zeros((1, 5, 2)) + np.arange(5)[:, None])]
    [(5, 2)]
    >>> as_renditions([np.eye(3)[:, :2], np.eye(3)])
    Traceback (most recent call last):
    ...
    ValueError: rendition 1 must have shape (T, 2), got (3, 3)
    """
    if hasattr(renditions, "detach"):  # torch.Tensor
        renditions = renditions.detach().cpu().numpy()
    if isinstance(renditions, np.ndarray):
        if renditions.ndim == 2:
            renditions = [renditions]
        elif renditions.ndim == 3:
            renditions = list(renditions)
        else:
            raise ValueError(f"renditions must be a list of (T, d) arrays, a (T, d) array or a "
                             f"(K, T, d) array, got shape {renditions.shape}")
    else:
        renditions = list(renditions)
        if renditions and all(np.ndim(r) == 1 for r in renditions):  # one list of points
            renditions = [renditions]
    if not renditions:
        raise ValueError("no renditions given")
    out, dim = [], None
    for i, r in enumerate(renditions):
        r = as_trajectory(r, f"rendition {i}", min_len=min_len, dim=dim)
        require_moving(r, f"rendition {i}")
        dim = r.shape[1]
        out.append(r)
    return out
def with_info(pred: Prediction, **info) -> Prediction:
    """``pred`` with ``info`` added to its ``info`` dict (a copy; ``pred`` is unchanged)."""
    return dataclasses.replace(pred, info={**pred.info, **info})


#: ``_target_`` values that mean GeoGP: a config node naming one is read as GeoGP fields
GEOGP_TARGETS = ("p2a.GeoGP", "p2a.model.geogp.GeoGP")


@runtime_checkable
class Predictor(Protocol):
    """What :class:`~p2a.skills.library.SkillLibrary`, the benchmark (:mod:`p2a.bench`) and the
    tube calibration accept: anything with these two methods (no base class to inherit).

    ``fit(demo)``: learn from one demonstration (T, d), d = 2 or 3 — or, for a predictor that
    takes several, a list of K renditions (each (T_k, d)); returns ``self``, raises
    ``ValueError`` on bad input. ``predict(prompt, max_steps=None, stop=True)``: the rest of
    the skill after ``prompt`` (k, d), in the prompt's frame, as a
    :class:`~p2a.prediction.Prediction` with ``positions`` (H, d) and ``std`` (H, m).
    ``max_steps`` caps H; ``stop=False`` asks a predictor with a stopping rule to run to
    ``max_steps`` (one without may ignore it). A predictor may take further keyword-only
    arguments that callers pass only when they know of them: GeoGP's ``alignment=`` (an
    :class:`~p2a.alignment.base.Alignment` already found, which the skill library hands on)
    and the DMP's oracle ``goal=`` (it declares ``uses_oracle_goal = True`` and refuses to
    predict without one; the benchmark passes it for a method with ``oracle_goal: true``).

    Optional, read where present: ``alignment`` (an
    :class:`~p2a.alignment.base.AlignmentStrategy`: what a skill library classifies a prompt
    with; without it the library uses its own), ``min_prompt`` (the shortest prompt it
    completes; default 3), ``renditions`` (the demos it was fitted on; default: those the
    library handed it), ``learn(demo)`` (add one rendition; default: refit on all of them).
    A prediction whose ``tube_inputs`` are set can be calibrated
    (:func:`p2a.bench.runner.tube_records`); to be calibrated from scratch the predictor
    takes ``calibration=`` (a bundled name, a dict, or a :class:`~p2a.uncertainty.TubeCalibration`).

    >>> import numpy as np
    >>> from p2a.geometry import Similarity
    >>> class Hold:                       # predicts that the prompt stays where it ended
    ...     def fit(self, demo):
    ...         self.demo = np.asarray(demo, float)
    ...         return self
    ...     def predict(self, prompt, max_steps=None, stop=True):
    ...         rest = np.repeat(np.asarray(prompt, float)[-1:], max_steps or 1, axis=0)
    ...         return Prediction(rest, np.zeros_like(rest), "converged", Similarity.identity(2))
    >>> isinstance(Hold(), Predictor)
    True
    >>> Hold().fit(np.eye(2)).predict(np.ones((3, 2)), max_steps=4).positions.shape
    (4, 2)
    """

    def fit(self, demo) -> Predictor:
        ...

    def predict(self, prompt, max_steps: int | None = None, stop: bool = True) -> Prediction:
        ...


def check_predictor(model, what: str = "model") -> Predictor:
    """``model`` if it is a :class:`Predictor` (has ``fit`` and ``predict``), else ``ValueError``.

    >>> check_predictor(object(), "method 'x'")
    Traceback (most recent call last):
    ...
    ValueError: method 'x': object is not a Predictor (it needs fit(demo) and predict(prompt))
    """
    if isinstance(model, type) or not isinstance(model, Predictor):
        raise ValueError(f"{what}: {type(model).__name__} is not a Predictor (it needs "
                         f"fit(demo) and predict(prompt))")
    return model
