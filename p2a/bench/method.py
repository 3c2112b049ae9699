"""A benchmark *method*: a model recipe plus how the benchmark should call it.

The model recipe is a Hydra ``_target_`` node (or a plain dict with one) naming any
:class:`~p2a.predictors.base.Predictor` — GeoGP, a peer, or a class of your own (one module
plus one ``conf/model`` YAML, docs/extending.md); :meth:`Method.make` builds a fresh, unfitted
model from it for every reference demonstration. Fields whose value is ``None`` are dropped
before building, so a config can leave a field "to the preset".

Example::

    >>> m = Method("dmp", {"_target_": "p2a.predictors.dmp.DMPPeer"}, oracle_goal=True)
    >>> type(m.make()).__name__
    'DMPPeer'
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from p2a.config import plain
from p2a.predictors.base import GEOGP_TARGETS, check_predictor

HORIZONS = ("model", "demo")


def _drop_none(node):
    if isinstance(node, dict):
        return {k: _drop_none(v) for k, v in node.items() if v is not None}
    if isinstance(node, list):
        return [_drop_none(v) for v in node]
    return node


@dataclass
class Method:
    """How to build and call one competitor.

    ``horizon``: ``"model"`` lets the model decide when to stop (its own stopping rule or the
    end of a replay; ``max_steps`` is left to the model's guard); ``"demo"`` asks for exactly
    ``len(reference) - len(prompt)`` steps, for models with no stopping rule (the Cartesian GP).
    ``oracle_goal``: the model's ``predict`` receives ``goal=`` the true end point.
    ``classify``: also run the skill-classification study with this model's settings
    (``library`` is then the ``model`` handed to ``SkillLibrary``: by default the model node's
    own fields for GeoGP, the whole ``_target_`` node for any other predictor).
    """

    name: str
    model: Any
    label: str | None = None
    horizon: str = "model"
    oracle_goal: bool = False
    classify: bool = False
    library: Any = None
    notes: str = ""
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        self.model = _drop_none(plain(self.model))
        self.library = _drop_none(plain(self.library))
        if not isinstance(self.model, dict) or "_target_" not in self.model:
            raise ValueError(f"method {self.name!r}: model must be a node with _target_, "
                             f"got {self.model!r}")
        if self.horizon not in HORIZONS:
            raise ValueError(f"method {self.name!r}: horizon must be one of {HORIZONS}, "
                             f"got {self.horizon!r}")
        if self.label is None:
            self.label = self.name
        if self.classify and self.library is None:
            if self.model["_target_"] in GEOGP_TARGETS:
                # SkillLibrary reads GeoGP fields from the same node (it ignores ``_target_``)
                self.library = {k: v for k, v in self.model.items() if k != "_target_"}
            else:   # SkillLibrary builds any other predictor from its node
                self.library = dict(self.model)

    @property
    def display(self) -> str:
        """Label for tables, with the oracle flagged."""
        return f"{self.label} (oracle goal)" if self.oracle_goal else self.label

    def make(self):
        """A fresh, unfitted model (``ValueError`` unless it is a Predictor)."""
        from hydra.utils import instantiate

        model = instantiate(self.model, _recursive_=False, _convert_="all")
        check_predictor(model, f"method {self.name!r}: {self.model['_target_']}")
        if getattr(model, "uses_oracle_goal", False) and not self.oracle_goal:
            raise ValueError(f"method {self.name!r}: {type(model).__name__} predicts only with the "
                             "oracle goal; set oracle_goal: true")
        return model

    def describe(self) -> dict:
        return {"name": self.name, "label": self.label, "display": self.display,
                "horizon": self.horizon, "oracle_goal": self.oracle_goal,
                "classify": self.classify, "model": self.model, "notes": self.notes}
