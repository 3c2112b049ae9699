"""Alignment strategies: the similarity mapping a demonstration's frame onto a prompt's.

A new strategy is one subclass of :class:`AlignmentStrategy` with a ``name``: defining the
class registers it, so configs can name it (docs/extending.md). :func:`register_alignment`
still registers a class under another name.

>>> import numpy as np
>>> from p2a.alignment import make_alignment
>>> demo = np.c_[np.linspace(0, 1, 50), np.sin(np.linspace(0, 3, 50))]
>>> found = make_alignment("procrustes").align(demo, 2.0 * demo[:20])
>>> found.matched_length, round(found.transform.scale, 6)
(20, 2.0)
"""
from __future__ import annotations

# the built-in strategies register themselves by name when their modules are imported
from p2a.alignment.base import Alignment, AlignmentStrategy, make_alignment, register_alignment
from p2a.alignment.paper import PaperAlignment
from p2a.alignment.procrustes import ProcrustesAlignment

__all__ = ["Alignment", "AlignmentStrategy", "PaperAlignment", "ProcrustesAlignment", "make_alignment",
           "register_alignment"]
