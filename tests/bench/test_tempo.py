"""Prompts redrawn at another pace (p2a.bench.tempo)."""

import doctest

import numpy as np
import pytest

import p2a.bench.tempo as tempo
from p2a import GeoGP
from p2a.bench.tempo import redrawn, tempo_rows


def test_docstring_example():
    assert doctest.testmod(tempo).failed == 0


def test_redrawn_keeps_the_path_and_changes_the_sample_count():
    t = np.linspace(0.0, 1.0, 101)
    path = np.c_[t, t ** 2, np.sin(t)]
    fast, slow = redrawn(path, 2.0), redrawn(path, 0.5)
    assert len(fast) == 51 and len(slow) == 201
    assert np.allclose(fast, path[::2]) and np.allclose(slow[::2], path)
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="rate"):
            redrawn(path, bad)
    with pytest.raises(ValueError, match="shape"):
        redrawn(path[:1], 2.0)


def test_the_default_continues_prompts_drawn_at_half_and_twice_the_pace():
    """Another demonstration of Sshape, moved and redrawn at 1/2, 1 and 2 times the pace: GeoGP()
    continues all three alike; with the tempo prior alone (paces within 1.5×, no wider tempo
    range), the faster and the slower prompt fail."""
    rates = [0.5, 1.0, 2.0]
    rows = tempo_rows(GeoGP, ["Sshape"], rates=rates, max_targets=2)
    narrow = tempo_rows(lambda: GeoGP(alignment={"name": "procrustes", "pace_range": 1.5,
                                                 "pace_weight": 0.3}),
                        ["Sshape"], rates=rates, max_targets=2)
    err = {r: max(row["shape_error"] for row in rows if row["rate"] == r) for r in rates}
    within = {r: min(row["shape_error"] for row in narrow if row["rate"] == r) for r in rates}
    assert max(err.values()) < 0.1, err
    assert within[0.5] > 0.2 and within[2.0] > 0.2 and within[1.0] < 0.1, within
    fast = [row for row in rows if row["rate"] == 2.0]
    assert all(1.5 < row["matched_length"] / row["prompt_length"] < 2.5 for row in fast)
