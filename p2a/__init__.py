"""p2a — Prompt2Auto: one demonstration in, a geometry-invariant skill out.

>>> from p2a import GeoGP, SkillLibrary
"""

from p2a.baselines import CartesianGP, ProcrustesReplay
from p2a.geogp import GeoGP, GeoGPConfig
from p2a.geometry import Similarity
from p2a.prediction import Prediction
from p2a.skills import Classification, SkillLibrary

__all__ = ["GeoGP", "GeoGPConfig", "CartesianGP", "ProcrustesReplay", "SkillLibrary",
           "Classification", "Similarity", "Prediction"]
__version__ = "0.1.0"
