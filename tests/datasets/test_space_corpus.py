"""The 3-D shape corpus: kinds and split, determinism, sampling, pose, 3-D-ness, and the surface maps."""

import ast
import doctest
import inspect

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import p2a.datasets.space_corpus as space_module
from p2a.datasets.corpus import HALVES, CorpusShape, get_shape
from p2a.datasets.space_corpus import (
    SPACE_KINDS,
    SURFACES,
    get_space_shape,
    onto_surface,
    space_corpus,
    space_corpus_names,
)
from p2a.geometry.paths import path_length


@pytest.fixture(scope="module")
def shapes():
    return space_corpus()


def _steps(p):
    return np.linalg.norm(np.diff(p, axis=0), axis=1)


def _box(points):
    lo, hi = points.min(axis=0), points.max(axis=0)
    return (lo + hi) / 2, float((hi - lo).max())


def _is_seeded(name):
    return "random" in name


def test_size_kinds_and_split(shapes):
    assert len(shapes) >= 40
    names = [s.name for s in shapes]
    assert len(set(names)) == len(names)
    assert names == space_corpus_names()
    assert [s.kind for s in shapes] == sorted((s.kind for s in shapes), key=SPACE_KINDS.index)
    for kind in SPACE_KINDS:
        group = [s for s in shapes if s.kind == kind]
        assert len(group) >= 6, kind
        assert {s.half for s in group} == set(HALVES), kind
        assert [s.half for s in group] == [HALVES[i % 2] for i in range(len(group))], kind


def test_arrays_are_clean(shapes):
    for s in shapes:
        assert isinstance(s, CorpusShape)
        p = s.points
        assert p.dtype == np.float64 and p.ndim == 2 and p.shape[1] == 3, s.name
        assert 150 <= len(p) <= 300, (s.name, len(p))
        assert np.isfinite(p).all(), s.name
        assert _steps(p).min() > 0, s.name                 # no two consecutive samples identical


def test_spacing_is_nearly_uniform(shapes):
    for s in shapes:
        d = _steps(s.points)
        bound = 1.1 if s.kind == "space_curve" else 2.0
        assert d.max() / d.min() < bound, s.name


def test_pose_bounds_and_variety(shapes):
    for s in shapes:
        centre, side = _box(s.points)
        assert 0.10 - 1e-12 <= side <= 0.20 + 1e-12, (s.name, side)
        assert np.linalg.norm(centre) <= 0.05 + 1e-12, s.name
    starts = np.array([s.points[0] for s in shapes])
    assert starts.std(axis=0).min() > 0.02
    headings = np.array([s.points[3] - s.points[0] for s in shapes])
    headings /= np.linalg.norm(headings, axis=1, keepdims=True)
    assert np.all(np.abs(headings.mean(axis=0)) < 0.4)    # start directions spread over the sphere


def test_shapes_are_genuinely_three_dimensional(shapes):
    for s in shapes:
        sv = np.linalg.svd(s.points - s.points.mean(axis=0), compute_uv=False)
        assert sv[-1] / sv[0] > 0.05, (s.name, sv)
    for s in space_corpus(seed=1, kinds=SPACE_KINDS):
        if _is_seeded(s.name):
            sv = np.linalg.svd(s.points - s.points.mean(axis=0), compute_uv=False)
            assert sv[-1] / sv[0] > 0.05, (s.name, sv)


def test_closed_space_curves_return_to_start(shapes):
    by_name = {s.name: s for s in shapes}
    for name in ("trefoil_knot", "torus_knot_2_5", "torus_knot_3_4", "viviani", "baseball_seam",
                 "random_spline_01"):
        p = by_name[name].points
        assert np.linalg.norm(p[-1] - p[0]) < 1e-9, name
    p = by_name["helix"].points
    assert np.linalg.norm(p[-1] - p[0]) > 0.05


def test_surface_shapes_keep_their_planar_samples(shapes):
    # each surface shape is its planar source's samples, mapped one by one (no resampling);
    # on the cylinder, which keeps lengths, every step is the planar step times the pose scale
    for s in shapes:
        if s.kind == "space_curve":
            continue
        source = get_shape(s.name.removeprefix(s.kind.removeprefix("on_") + "_")).points
        assert len(s.points) == len(source), s.name
        if s.kind == "on_cylinder":
            scale = _steps(s.points) / _steps(source)
            assert np.ptp(scale) / scale.mean() < 0.01, s.name


def test_determinism_and_seed(shapes):
    again = space_corpus()
    for a, b in zip(shapes, again):
        assert a.name == b.name and np.array_equal(a.points, b.points)
    other = {s.name: s for s in space_corpus(seed=1)}
    for s in shapes:
        changed = not np.array_equal(s.points, other[s.name].points)
        assert changed == _is_seeded(s.name), s.name
    assert any(_is_seeded(s.name) for s in shapes if s.kind == "space_curve")


def test_lookup_and_filters(shapes):
    by_name = {s.name: s for s in shapes}
    assert np.array_equal(get_space_shape("helix").points, by_name["helix"].points)
    seeded = get_space_shape("random_spline_00", seed=7)
    assert np.array_equal(seeded.points, {s.name: s for s in space_corpus(seed=7)}["random_spline_00"].points)
    assert {s.kind for s in space_corpus(kinds="on_sphere")} == {"on_sphere"}
    assert {s.kind for s in space_corpus(kinds=["on_saddle", "space_curve"])} == {"on_saddle", "space_curve"}
    dev, test = space_corpus_names(half="dev"), space_corpus_names(half="test")
    assert sorted(dev + test) == sorted(by_name) and not set(dev) & set(test)
    assert all(by_name[n].half == "dev" for n in dev)
    assert space_corpus_names(kinds="on_cylinder", half="test") == [
        s.name for s in space_corpus(kinds="on_cylinder", half="test")]
    with pytest.raises(ValueError, match="nope"):
        get_space_shape("nope")
    with pytest.raises(ValueError, match="squiggle"):
        space_corpus(kinds="squiggle")
    with pytest.raises(ValueError, match="squiggle"):
        space_corpus_names(kinds=["space_curve", "squiggle"])
    with pytest.raises(ValueError, match="train"):
        space_corpus(half="train")


# --------------------------------------------------------------------------- onto_surface


def _check_surface(planar, out, surface, curvature=1.0):
    """The exact surface equation of :func:`onto_surface` holds for every output point."""
    (cx, cy), size = _box(planar)
    x, y = planar[:, 0] - cx, planar[:, 1] - cy
    tol = 1e-9 * size
    if surface in ("saddle", "bent_board"):
        z = curvature * (x ** 2 - y ** 2) / size if surface == "saddle" else curvature * x ** 2 / size
        np.testing.assert_allclose(out[:, :2], planar, rtol=0, atol=tol)
        np.testing.assert_allclose(out[:, 2], z, rtol=0, atol=tol)
        return
    radius = 2 * size / (np.pi * curvature)
    if surface == "cylinder":
        np.testing.assert_allclose(out[:, 1], planar[:, 1], rtol=0, atol=tol)
        distance = np.hypot(out[:, 0] - cx, out[:, 2] - radius)             # from the axis
    else:
        distance = np.linalg.norm(out - [cx, cy, radius], axis=1)           # from the centre
    np.testing.assert_allclose(distance, radius, rtol=0, atol=tol)


@pytest.fixture(scope="module")
def wavy():
    t = np.linspace(0.0, 1.0, 200)
    return np.column_stack([3.0 + 2.0 * t, -1.0 + 0.8 * np.sin(7 * t) + 0.3 * t])


@pytest.mark.parametrize("surface", SURFACES)
def test_surface_equations_hold(wavy, surface):
    for curvature in (1.0, 0.4, 1.8):
        out = onto_surface(wavy, surface, curvature)
        assert out.shape == (len(wavy), 3) and out.dtype == np.float64
        _check_surface(wavy, out, surface, curvature)
    assert np.array_equal(onto_surface(wavy, surface), onto_surface(wavy, surface))


def test_surface_maps_touch_the_plane_and_scale(wavy):
    for surface in SURFACES:
        flat = onto_surface(wavy, surface, curvature=0.0)
        np.testing.assert_allclose(flat, np.column_stack([wavy, np.zeros(len(wavy))]), atol=1e-12)
        big = onto_surface(5.0 * wavy + [2.0, -3.0], surface)
        np.testing.assert_allclose(big - [2.0, -3.0, 0.0], 5.0 * onto_surface(wavy, surface), atol=1e-9)
        assert onto_surface(wavy, surface, curvature=-1.0)[:, 2].min() <= 0.0
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert onto_surface(square, "sphere")[:, 2].min() > 0                  # bends towards +z
    single = onto_surface(np.ones((3, 2)), "sphere")                       # all points coincide
    np.testing.assert_array_equal(single, [[1.0, 1.0, 0.0]] * 3)


def test_cylinder_unrolls_to_the_input(wavy):
    out = onto_surface(wavy, "cylinder")
    (cx, _), size = _box(wavy)
    radius = 2 * size / np.pi
    angle = np.arctan2(out[:, 0] - cx, radius - out[:, 2])
    unrolled = np.column_stack([cx + radius * angle, out[:, 1]])
    np.testing.assert_allclose(unrolled, wavy, rtol=0, atol=1e-12 * size)
    assert np.ptp(angle) == pytest.approx(np.pi / 2)                        # S wide: a 90 degree wrap


def test_onto_surface_rejects_bad_input(wavy):
    with pytest.raises(ValueError, match=r"\(T, 2\)"):
        onto_surface(np.zeros((5, 3)), "cylinder")
    with pytest.raises(ValueError, match=r"\(T, 2\)"):
        onto_surface(np.zeros(5), "cylinder")
    with pytest.raises(ValueError, match="at least 2"):
        onto_surface(np.zeros((1, 2)), "sphere")
    bad = wavy.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        onto_surface(bad, "saddle")
    bad[3, 1] = np.inf
    with pytest.raises(ValueError, match="finite"):
        onto_surface(bad, "saddle")
    with pytest.raises(ValueError, match="torus"):
        onto_surface(wavy, "torus")
    with pytest.raises(ValueError, match="curvature"):
        onto_surface(wavy, "sphere", curvature=np.nan)


_unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def planar_polylines(draw):
    """Random planar polylines of 2-40 points, of any scale (1e-3 to 1e3) and position."""
    n = draw(st.integers(2, 40))
    unit = draw(arrays(np.float64, (n, 2), elements=_unit))
    assume(np.ptp(unit, axis=0).max() > 1e-3)
    scale = draw(st.floats(1e-3, 1e3))
    shift = np.array([draw(st.floats(-10.0, 10.0)), draw(st.floats(-10.0, 10.0))]) * scale
    return scale * unit + shift


@settings(max_examples=60, deadline=None)
@given(planar=planar_polylines(), surface=st.sampled_from(SURFACES), curvature=st.floats(0.1, 2.0))
def test_property_surface_equation_holds(planar, surface, curvature):
    out = onto_surface(planar, surface, curvature)
    assert out.shape == (len(planar), 3) and np.isfinite(out).all()
    _check_surface(planar, out, surface, curvature)


@settings(max_examples=60, deadline=None)
@given(planar=planar_polylines(), curvature=st.floats(0.1, 2.0))
def test_property_cylinder_preserves_length(planar, curvature):
    """The cylinder is developable: each 3-D step is the chord of the 2-D step's arc, so the
    unrolled curve has the planar path length exactly, and the 3-D polyline's length falls
    short of it only by the chord deficit (a factor 1 - theta^2 / 24 for a step turning theta)."""
    out = onto_surface(planar, "cylinder", curvature)
    (cx, _), size = _box(planar)
    radius = 2 * size / (np.pi * curvature)
    angle = np.arctan2(out[:, 0] - cx, radius - out[:, 2])
    unrolled = np.column_stack([cx + radius * angle, out[:, 1]])
    planar_length = path_length(planar)
    assert path_length(unrolled) == pytest.approx(planar_length, rel=1e-9, abs=1e-12 * size)
    dx, dy = np.diff(planar, axis=0).T
    chord = np.hypot(2 * radius * np.sin(dx / (2 * radius)), dy)
    np.testing.assert_allclose(_steps(out), chord, rtol=1e-9, atol=1e-12 * size)
    theta = np.abs(dx).max() / radius
    shortest = planar_length * (1 - theta ** 2 / 24) - 1e-12 * size
    assert shortest <= path_length(out) <= planar_length * (1 + 1e-12)


def test_docstring_examples_and_lazy_plotting():
    result = doctest.testmod(space_module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
    top = ast.parse(inspect.getsource(space_module)).body
    imported = [a.name for node in top if isinstance(node, ast.Import) for a in node.names]
    imported += [node.module for node in top if isinstance(node, ast.ImportFrom)]
    assert not any(name.startswith("matplotlib") for name in imported)
    for name in space_module.__all__:
        obj = getattr(space_module, name)
        if inspect.isfunction(obj):
            assert obj.__doc__ and ">>>" in obj.__doc__, name
