"""p2a — Prompt2Auto: one demonstration in, a geometry-invariant skill out.

>>> from p2a import GeoGP, SkillLibrary

The names below are imported on first use (PEP 562), so a tool that only needs a light
module — an app checking its settings, ``p2a.sim.settings`` — does not pay for torch and
GPyTorch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from p2a._lazy import lazy_exports

#: public name -> the module that defines it
_EXPORTS = {"GeoGP": "p2a.geogp", "GeoGPConfig": "p2a.geogp", "CartesianGP": "p2a.baselines",
            "ProcrustesReplay": "p2a.baselines", "SkillLibrary": "p2a.skills",
            "Classification": "p2a.skills", "Similarity": "p2a.geometry",
            "Prediction": "p2a.prediction"}

__all__ = ["GeoGP", "GeoGPConfig", "CartesianGP", "ProcrustesReplay", "SkillLibrary",
           "Classification", "Similarity", "Prediction"]
__version__ = "0.1.0"

if TYPE_CHECKING:
    from p2a.baselines import CartesianGP, ProcrustesReplay
    from p2a.geogp import GeoGP, GeoGPConfig
    from p2a.geometry import Similarity
    from p2a.prediction import Prediction
    from p2a.skills import Classification, SkillLibrary


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
