"""p2a — Prompt2Auto: one demonstration in, a geometry-invariant skill out.

>>> from p2a import GeoGP, SkillLibrary

The names below are imported on first use (PEP 562), so a tool that only needs a light
module — an app checking its settings, ``p2a.sim.takeover.settings`` — does not pay for torch and
GPyTorch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from p2a._lazy import lazy_exports

#: public name -> the module that defines it
_EXPORTS = {"GeoGP": "p2a.model.geogp", "GeoGPConfig": "p2a.model.presets",
            "CartesianGP": "p2a.predictors.cartesian_gp", "ProcrustesReplay": "p2a.predictors.replay",
            "SkillLibrary": "p2a.skills.library", "Classification": "p2a.skills.library",
            "Similarity": "p2a.geometry.similarity", "Prediction": "p2a.prediction", "Drawing": "p2a.drawing"}

__all__ = ["GeoGP", "GeoGPConfig", "CartesianGP", "ProcrustesReplay", "SkillLibrary",
           "Classification", "Similarity", "Prediction", "Drawing"]
__version__ = "0.1.0"

if TYPE_CHECKING:
    from p2a.drawing import Drawing
    from p2a.geometry.similarity import Similarity
    from p2a.model.geogp import GeoGP
    from p2a.model.presets import GeoGPConfig
    from p2a.prediction import Prediction
    from p2a.predictors.cartesian_gp import CartesianGP
    from p2a.predictors.replay import ProcrustesReplay
    from p2a.skills.library import Classification, SkillLibrary


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
