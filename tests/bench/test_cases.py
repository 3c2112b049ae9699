import numpy as np
import pytest

from p2a.bench.cases import cut_index, make_cases, skill_library_demos
from p2a.datasets import lasa


def test_cases_are_moved_cut_copies_of_other_demos():
    cases = make_cases(["Angle"], fractions=[0.2, 0.5], jitter=[0.0, 0.001], seed=3)
    assert len(cases) == 6 * 2 * 2
    demos = lasa.load_shape("Angle")
    for c in cases:
        assert c.demo != c.reference and c.half == "dev"
        assert 0.5 <= c.scale <= 2.0 and -np.pi <= c.angle < np.pi
        moved = c.similarity.apply(demos[c.demo])
        assert np.allclose(c.target, moved)
        assert np.allclose(c.truth, moved[c.k:])
        if c.jitter == 0:
            assert np.allclose(c.prompt, moved[:c.k])
        else:
            noise = c.prompt - moved[:c.k]
            assert 0.3 * c.jitter < noise.std() < 3 * c.jitter
        seg = np.linalg.norm(np.diff(moved, axis=0), axis=1)
        done = seg[: c.k - 1].sum() / seg.sum()
        assert c.fraction - 0.03 <= done <= c.fraction + 0.03
        assert np.allclose(c.goal, moved[-1])


def test_cases_do_not_depend_on_the_subset_or_shard():
    a = {c.case_id: c for c in make_cases(["Angle", "Line"], fractions=[0.3], jitter=[0.0])}
    b = {c.case_id: c for c in make_cases(["Line"], fractions=[0.3], jitter=[0.0])}
    for cid, c in b.items():
        assert np.array_equal(c.prompt, a[cid].prompt)
    c2 = {c.case_id: c for c in make_cases(["Line"], fractions=[0.3], jitter=[0.0], seed=1)}
    assert not np.allclose(c2[cid].prompt, b[cid].prompt)


def test_fractions_share_one_similarity_and_max_targets():
    cases = make_cases(["Line"], fractions=[0.2, 0.5], jitter=[0.0], max_targets=2)
    assert len(cases) == 4
    by_demo = {}
    for c in cases:
        by_demo.setdefault(c.demo, set()).add((c.scale, c.angle))
    assert all(len(v) == 1 for v in by_demo.values())


def test_cut_index_bounds():
    pts = np.c_[np.linspace(0, 1, 100), np.zeros(100)]
    assert cut_index(pts, 0.5, 5) in (50, 51)
    assert cut_index(pts, 0.01, 12) == 12
    with pytest.raises(ValueError):
        cut_index(pts, 1.0, 5)


def test_library_has_one_demo_per_shape():
    lib = skill_library_demos()
    assert sorted(lib) == lasa.shape_names()
    assert all(d.shape == (200, 2) for d in lib.values())
