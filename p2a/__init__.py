"""p2a — Prompt2Auto: one demonstration in, a geometry-invariant skill out.

>>> from p2a import GeoGP, SkillLibrary
"""

from p2a.geogp import GeoGP, GeoGPConfig
from p2a.geometry import Similarity
from p2a.prediction import Prediction

__all__ = ["GeoGP", "GeoGPConfig", "Similarity", "Prediction"]
__version__ = "0.1.0"
