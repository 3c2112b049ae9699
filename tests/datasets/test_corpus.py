"""The planar shape corpus: coverage of the kinds, the split, determinism, sampling and geometry."""

import ast
import doctest
import inspect

import numpy as np
import pytest

import p2a.datasets.corpus as corpus_module
from p2a.datasets.corpus import HALVES, KINDS, CorpusShape, corpus, corpus_names, get_shape

RANDOM_KINDS = ("random_smooth", "random_cornered")


@pytest.fixture(scope="module")
def shapes():
    return corpus()


def _by_kind(shapes, *kinds):
    return [s for s in shapes if s.kind in kinds]


def _steps(p):
    return np.linalg.norm(np.diff(p, axis=0), axis=1)


def _turns(p):
    """Turn angle (rad, signed) between consecutive steps."""
    v = np.diff(p, axis=0)
    a = np.diff(np.arctan2(v[:, 1], v[:, 0]))
    return (a + np.pi) % (2 * np.pi) - np.pi


def _crosses_itself(p):
    """Whether two non-adjacent segments of the polyline properly intersect."""
    a, b = p[:-1], p[1:]
    d = b - a

    def side(o, u, q):                      # sign of cross(u, q - o), all pairs
        return np.sign(u[:, None, 0] * (q[None, :, 1] - o[:, None, 1])
                       - u[:, None, 1] * (q[None, :, 0] - o[:, None, 0]))

    proper = (side(a, d, a) * side(a, d, b) < 0) & (side(a, d, a).T * side(a, d, b).T < 0)
    i, j = np.nonzero(np.triu(proper, k=2))
    closed_wrap = (i == 0) & (j == len(d) - 1)
    return bool(np.any(~closed_wrap))


def test_size_kinds_and_split(shapes):
    assert len(shapes) >= 60
    assert len({s.name for s in shapes}) == len(shapes)
    assert [s.name for s in shapes] == corpus_names()
    for kind in KINDS:
        group = _by_kind(shapes, kind)
        assert len(group) >= 5, kind
        assert {s.half for s in group} == set(HALVES), kind
    halves = [s.half for s in shapes]
    assert abs(halves.count("dev") - halves.count("test")) <= len(KINDS)


def test_arrays_are_clean(shapes):
    for s in shapes:
        assert isinstance(s, CorpusShape)
        p = s.points
        assert p.dtype == np.float64 and p.ndim == 2 and p.shape[1] == 2, s.name
        assert np.isfinite(p).all(), s.name
        assert _steps(p).min() > 0, s.name                 # no two consecutive samples identical
        assert _steps(p).sum() > 0.05, s.name


def test_spacing_is_nearly_uniform(shapes):
    for s in shapes:
        d = _steps(s.points)
        assert d.max() / d.min() < 1.5, s.name


def test_sample_counts(shapes):
    for s in shapes:
        n = len(s.points)
        low, high = {"short": (40, 60), "long": (800, 1200)}.get(s.kind, (150, 300))
        assert low <= n <= high, (s.name, n)


def test_bounding_box_and_pose_vary(shapes):
    for s in shapes:
        side = np.ptp(s.points, axis=0).max()
        assert 0.08 <= side <= 0.25, (s.name, side)
    starts = np.array([s.points[0] for s in shapes])
    assert starts.std(axis=0).min() > 0.02
    headings = np.array([np.arctan2(*(s.points[3] - s.points[0])[::-1]) for s in shapes])
    octants = np.floor((headings + np.pi) / (np.pi / 4)).astype(int) % 8
    assert len(set(octants)) == 8


def test_closed_shapes_return_to_start(shapes):
    for s in _by_kind(shapes, "closed"):
        assert np.linalg.norm(s.points[-1] - s.points[0]) <= 1.5 * _steps(s.points).mean(), s.name


def test_cornered_shapes_keep_sharp_corners(shapes):
    for s in _by_kind(shapes, "cornered", "random_cornered"):
        assert np.abs(_turns(s.points)).max() > np.radians(60), s.name
    square = np.degrees(np.abs(_turns(get_shape("square").points)))
    assert np.sum(np.abs(square - 90) < 0.5) == 4           # each corner is one sample, turned 90°
    cusps = np.degrees(np.abs(_turns(get_shape("astroid").points)))
    assert np.sum(cusps > 150) == 4


def test_random_smooth_shapes_are_smooth(shapes):
    for s in _by_kind(shapes, "random_smooth"):
        assert np.abs(_turns(s.points)).max() < np.radians(30), s.name


def test_self_approaching_shapes_come_close_to_themselves(shapes):
    for s in _by_kind(shapes, "self_approaching"):
        p = s.points
        arc = np.concatenate([[0.0], np.cumsum(_steps(p))])
        far_along = np.abs(arc[:, None] - arc[None, :]) > 0.2 * arc[-1]
        close = np.linalg.norm(p[:, None] - p[None, :], axis=2) < 0.05 * np.ptp(p, axis=0).max()
        assert np.any(far_along & close), s.name
        assert np.linalg.norm(p[-1] - p[0]) > 2 * _steps(p).mean(), s.name      # open strokes


def test_spirals_wind_and_eights_cross(shapes):
    for s in _by_kind(shapes, "spiral"):
        assert abs(_turns(s.points).sum()) > 2 * np.pi, s.name
    for s in _by_kind(shapes, "figure_eight"):
        assert _crosses_itself(s.points), s.name
    assert not _crosses_itself(get_shape("circle").points)


def test_determinism_and_seed(shapes):
    again = corpus()
    for a, b in zip(shapes, again):
        assert a.name == b.name and np.array_equal(a.points, b.points)
    other = {s.name: s for s in corpus(seed=1)}
    for s in shapes:
        changed = not np.array_equal(s.points, other[s.name].points)
        assert changed == (s.kind in RANDOM_KINDS or s.name == "long_random_spline"), s.name


def test_lookup_and_filters(shapes):
    by_name = {s.name: s for s in shapes}
    assert np.array_equal(get_shape("star5").points, by_name["star5"].points)
    seeded = get_shape("random_smooth_03", seed=7)
    assert np.array_equal(seeded.points, {s.name: s for s in corpus(seed=7)}["random_smooth_03"].points)
    with pytest.raises(ValueError, match="nope"):
        get_shape("nope")
    assert {s.kind for s in corpus(kinds="spiral")} == {"spiral"}
    assert {s.kind for s in corpus(kinds=["short", "long"])} == {"short", "long"}
    dev, test = corpus_names(half="dev"), corpus_names(half="test")
    assert sorted(dev + test) == sorted(by_name) and not set(dev) & set(test)
    assert all(by_name[n].half == "dev" for n in dev)
    assert corpus_names(kinds="closed", half="test") == [s.name for s in corpus(kinds="closed", half="test")]
    with pytest.raises(ValueError, match="squiggle"):
        corpus(kinds="squiggle")
    with pytest.raises(ValueError, match="train"):
        corpus(half="train")


def test_docstring_examples_and_lazy_plotting():
    result = doctest.testmod(corpus_module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
    top = ast.parse(inspect.getsource(corpus_module)).body
    imported = [a.name for node in top if isinstance(node, ast.Import) for a in node.names]
    imported += [node.module for node in top if isinstance(node, ast.ImportFrom)]
    assert not any(name.startswith("matplotlib") for name in imported)
