"""ProcrustesAlignment fits planar candidates a block at a time: the same alignments, bit for
bit, as fitting every candidate at once."""

import numpy as np
import pytest

from p2a.alignment.base import make_alignment
from p2a.alignment.procrustes import _PlanarFits
from p2a.datasets.demos import demo_names, load_demo
from p2a.geometry.similarity import Similarity
from p2a.model.presets import PRESETS


def _fields(a):
    T = a.transform
    return (T.scale, T.angle, tuple(T.translation), a.residual, a.score, a.matched_length,
            a.matched_start, tuple(sorted(a.info.items())))


@pytest.mark.parametrize("spec", [PRESETS["default"]["alignment"], PRESETS["segments"]["alignment"],
                                  {"name": "procrustes"}])
def test_fitting_in_blocks_is_fitting_at_once(spec, monkeypatch):
    strategy = make_alignment(spec)
    demos = [load_demo(n) for n in demo_names() if load_demo(n).shape[1] == 2]
    prompts = [Similarity(1.3, 0.7, np.array([0.2, -0.1])).apply(demos[1][:60]),
               1.8 * demos[-1][:30] + 0.3, demos[0][:len(demos[0]) // 2][::2]]
    blocked = [[_fields(a) for a in strategy.align_many(demos, p)] for p in prompts]
    monkeypatch.setattr(_PlanarFits, "BLOCK", 10 ** 9)    # one block: every candidate at once
    whole = [[_fields(a) for a in strategy.align_many(demos, p)] for p in prompts]
    assert blocked == whole
    monkeypatch.setattr(_PlanarFits, "BLOCK", 1)           # one candidate a block
    assert [[_fields(a) for a in strategy.align_many(demos, p)] for p in prompts] == whole
