"""The batched alignment's shortcuts (cached arc lengths, segment-wise argmin, the planar
similarity fast path) answer exactly as the plain computations do."""

import gc

import numpy as np
import pytest

from p2a.alignment import procrustes
from p2a.alignment.procrustes import ProcrustesAlignment, _demo_arcs, _segment_argmin
from p2a.geometry.paths import arc_length
from p2a.geometry.similarity import Similarity


def _demo(seed: int, n: int = 80) -> np.ndarray:
    t = np.linspace(0, 3, n)
    return np.c_[t, np.sin(t * (1 + seed))] + 0.01 * seed


def _same(a, b) -> bool:
    ta, tb = a.transform, b.transform
    return (ta.scale == tb.scale and ta.angle == tb.angle
            and np.array_equal(ta.translation, tb.translation) and a.residual == b.residual
            and (a.matched_start, a.matched_length) == (b.matched_start, b.matched_length)
            and a.score == b.score and a.info == b.info)


def test_cached_arcs_follow_a_changed_or_new_array():
    demo = _demo(1)
    s, lengths, key = _demo_arcs(demo, 3)
    assert np.array_equal(s, arc_length(demo)) and key == (80, 3, 80)
    assert not s.flags.writeable and not lengths.flags.writeable
    demo[10:] *= 2.0                               # changed in place: computed afresh
    assert np.array_equal(_demo_arcs(demo, 3)[0], arc_length(demo))
    key = id(demo)
    del demo
    gc.collect()
    assert key not in procrustes._ARCS             # the entry left with its array
    rest = np.zeros((5, 2))                        # a pen at rest: no prefix moves
    assert len(_demo_arcs(rest, 3)[1]) == 0 and _demo_arcs(rest, 3)[2] is None
    assert np.array_equal(_demo_arcs(list(_demo(2)), 3)[0], arc_length(_demo(2)))


@pytest.mark.parametrize("spec", [
    {"pace_range": 1.5, "pace_weight": 0.3, "tempo_range": 4.0, "coarse_points": 32, "refine_top": 2},
    {"pace_range": 1.5, "relative_pace": 3.0, "tempo_range": 6.0, "coarse_points": 32, "refine_top": 2},
    {"segments": True, "pace_range": 1.5, "pace_weight": 3.0, "coarse_points": 16, "start_stride": 8,
     "refine_top": 2, "start_factor": 1.5},
])
def test_align_many_of_shared_demos_matches_one_by_one(spec):
    strategy = ProcrustesAlignment(**spec)
    demos = [_demo(i % 3) for i in range(6)]
    demos += [demos[0], demos[0][::2]]             # the same array twice, and a view
    prompt = 1.3 * _demo(1)[:40] + 0.2
    batch = strategy.align_many(demos, prompt)
    cached = strategy.align_many(demos, prompt)    # every demo's arcs from the cache
    fresh = strategy.align_many([d.copy() for d in demos], prompt)
    plain = strategy.align_many([d.tolist() for d in demos], prompt)   # never cached
    for a, b, c, d in zip(batch, cached, fresh, plain):
        assert _same(a, b) and _same(a, c) and _same(a, d)


def test_segment_argmin_is_argmin_of_each_slice():
    rng = np.random.default_rng(0)
    values = rng.integers(0, 4, 60).astype(float)
    values[[7, 30, 31]] = np.nan
    values[40] = -0.0
    counts = np.array([5, 10, 1, 20, 4, 20])
    bounds = np.r_[0, np.cumsum(counts)]
    want = [k + int(np.argmin(values[k:e])) for k, e in zip(bounds[:-1], bounds[1:])]
    assert _segment_argmin(values, counts).tolist() == want
    with pytest.raises(ValueError):
        _segment_argmin(values[:5], np.array([5, 0]))


def test_planar_fast_path_is_the_constructor():
    for scale, angle, t in [(1.5, 0.3, np.array([0.1, -2.0])), (2.0, -3.0, np.zeros(2))]:
        fast, slow = Similarity._planar(scale, angle, t), Similarity(scale, angle, t)
        assert repr(fast) == repr(slow) and np.array_equal(fast.rotation, slow.rotation)
        assert fast.translation is t and fast.reflection is False and fast.angle == slow.angle
    for bad in [(0.0, 0.1, np.zeros(2)), (1.0, np.nan, np.zeros(2)), (1.0, 0.1, np.array([np.inf, 0]))]:
        with pytest.raises(ValueError):
            Similarity._planar(*bad)
