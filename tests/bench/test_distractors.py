import doctest

import numpy as np
import pytest

from p2a import GeoGP
from p2a.bench import distractors as distractors_module
from p2a.bench.cases import make_cases
from p2a.bench.distractors import distractors, rendition_ceiling


def test_distractors_are_reproducible_lasa_sized_strokes():
    a, b = distractors(6, seed=2), distractors(6, seed=2)
    assert [n for n, _ in a] == [n for n, _ in b]
    assert all(np.array_equal(x, y) for (_, x), (_, y) in zip(a, b))
    for _, d in a:
        assert d.shape == (200, 2) and 0.079 < np.ptp(d, axis=0).max() < 0.21
    assert not np.array_equal(a[0][1], distractors(1, seed=3)[0][1])


def test_the_rendition_ceiling_counts_prompts_that_some_rendition_wins():
    cases = make_cases(["CShape", "Sine"], fractions=[0.5], jitter=[0.0], max_targets=2)
    alignment = GeoGP().alignment
    line = np.c_[np.linspace(0, 0.1, 200), np.zeros(200)]
    far = rendition_ceiling(cases, [line], alignment)
    assert far["prompts"] == 4 and far["ceiling"] == 1.0 and far["reference"] == 1.0
    assert all(r < v for r, v in zip(far["best_rendition"], far["best_rival"]))
    # each prompt's own (unmoved) source among the rivals fits it exactly: no rendition wins
    own = rendition_ceiling(cases, [c.target for c in cases], alignment)
    assert own["ceiling"] == 0.0 and own["reference"] == 0.0
    with pytest.raises(ValueError, match="at least one case and one rival"):
        rendition_ceiling(cases, [], alignment)


def test_the_module_examples_run():
    assert doctest.testmod(distractors_module).failed == 0
