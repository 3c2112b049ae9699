import os

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

from p2a.data import load_demo  # noqa: E402
from p2a.geometry import Similarity  # noqa: E402


@pytest.fixture(scope="session")
def demos():
    return {n: load_demo(n) for n in ("treble_clef", "alpha", "s", "spiral", "figure_eight", "heart")}


@pytest.fixture
def moved():
    """A fixed similarity: scale 1.7, 0.9 rad, shifted."""
    return Similarity(1.7, 0.9, np.array([0.3, -0.2]))
