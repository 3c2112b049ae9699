import numpy as np
import pytest

from p2a.datasets import lasa


def test_thirty_shapes_load_offline_seven_demos_in_metres():
    names = lasa.shape_names()
    assert len(names) == 30 and names == sorted(names)
    demos = lasa.load_shape("GShape")
    assert len(demos) == 7
    for d in demos:
        assert d.shape == (200, 2) and np.all(np.isfinite(d))
        assert np.allclose(d[-1], 0.0, atol=1e-3)         # LASA demos end at the origin
        assert 0.1 < np.ptp(d, axis=0).max() < 0.25        # ~20 cm board


def test_halves_are_fixed_disjoint_and_alternate():
    h = lasa.split_halves()
    assert len(h["dev"]) == len(h["test"]) == 15
    assert not set(h["dev"]) & set(h["test"])
    names = lasa.shape_names()
    assert h["dev"] == names[0::2] and h["test"] == names[1::2]
    assert lasa.half_of(names[0]) == "dev" and lasa.half_of(names[1]) == "test"


def test_resolve_and_shard():
    assert lasa.resolve_shapes("all") == lasa.shape_names()
    assert lasa.resolve_shapes(["test", "Angle"]) == sorted(lasa.split_halves()["test"] + ["Angle"])
    with pytest.raises(ValueError, match="unknown LASA shape"):
        lasa.resolve_shapes(["NoSuchShape"])
    names = lasa.shape_names()
    parts = [lasa.shard(names, i, 4) for i in range(4)]
    assert sorted(sum(parts, [])) == names
    with pytest.raises(ValueError):
        lasa.shard(names, 4, 4)


def test_mixed_shapes_keep_only_the_same_motion():
    demos = lasa.load_shape("Multi_Models_1")
    same = lasa.same_motion("Multi_Models_1", demos, 0)
    assert same == [1, 2]
    assert lasa.same_motion("Angle", lasa.load_shape("Angle"), 3) == [0, 1, 2, 4, 5, 6]


def test_resampling_modes():
    raw = np.c_[np.linspace(0, 1, 1000) ** 2, np.zeros(1000)]
    t = lasa.prepare(raw, 50, 1.0, "time")
    a = lasa.prepare(raw, 50, 1.0, "arclength")
    assert t.shape == a.shape == (50, 2)
    assert np.allclose(np.diff(a[:, 0]), 1 / 49)
    with pytest.raises(ValueError):
        lasa.prepare(raw, 50, 1.0, "bogus")
