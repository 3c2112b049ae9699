"""GeoGP, the peers and the library on (T, 3) skills: SE(3) × scale equivariance, exact
moved prefixes of space curves, and 2-D / 3-D never mixed silently."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from p2a import CartesianGP, GeoGP, ProcrustesReplay, Similarity, SkillLibrary
from p2a.bench.exact_prefix import exact_prefix_rows, summarise
from p2a.datasets.space_corpus import get_space_shape

quaternions = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1)
similarities_3d = st.builds(
    lambda q, s, t: Similarity(s, Rotation.from_quat(q).as_matrix(), np.array(t)),
    quaternions, st.floats(0.1, 10), st.lists(st.floats(-50, 50), min_size=3, max_size=3))


@pytest.fixture(scope="module")
def knot():
    return get_space_shape("trefoil_knot").points


@pytest.fixture(scope="module")
def knot_model(knot):
    return GeoGP().fit(knot)


@settings(max_examples=15, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(T=similarities_3d, frac=st.floats(0.2, 0.7), wobble=st.floats(0.0, 0.003))
def test_3d_prediction_is_equivariant(knot, knot_model, T, frac, wobble):
    """predict(s·R·prompt + t) == s·R·predict(prompt) + t to 1e-6 of the trajectory size, for
    any rotation of space, scale 0.1–10 and shift."""
    k = int(frac * len(knot))
    rng = np.random.default_rng(int(frac * 1e6))
    prompt = knot[:k] + wobble * np.ptp(knot, axis=0).max() * rng.normal(size=(k, 3))
    base = knot_model.predict(prompt, max_steps=300)
    moved = knot_model.predict(T.apply(prompt), max_steps=300)
    size = T.scale * np.ptp(prompt, axis=0).max()
    assert moved.steps == base.steps and moved.stop_reason == base.stop_reason
    assert np.abs(moved.positions - T.apply(base.positions)).max() <= 1e-6 * size
    assert moved.transform.scale == pytest.approx(T.scale * base.transform.scale, rel=1e-9)
    assert np.allclose(moved.tube(0.9), T.scale * base.tube(0.9), rtol=1e-6)


def test_fitting_a_moved_3d_demo_learns_the_same_skill(knot, knot_model):
    """The start frame turns with the demo, so the features — and the GP — are the same."""
    T = Similarity(3.0, Rotation.from_euler("zyx", [0.4, -1.2, 2.0]).as_matrix(), [1.0, -2.0, 0.5])
    moved = GeoGP().fit(T.apply(knot))
    prompt = knot[:90]
    a, b = knot_model.predict(prompt), moved.predict(prompt)
    assert a.steps == b.steps
    assert np.abs(a.positions - b.positions).max() <= 1e-6 * np.ptp(knot, axis=0).max()


@pytest.mark.parametrize("name", ["helix", "lissajous_1_2_3", "cylinder_star5", "sphere_heart"])
def test_exact_moved_prefixes_of_space_curves(name):
    """Measured (``python -m experiments.corpus_check corpus=space``): median 0.025 % / worst
    0.28 % on the dev half, 0.038 % / 0.95 % on the test half."""
    rows = exact_prefix_rows(GeoGP, [get_space_shape(name)], fractions=[0.3, 0.6])
    s = summarise(rows)
    assert s["worst_shape_error"] <= 0.01 and s["worst_stop_error"] <= 0.03
    assert all(r["stop_reason"] == "converged" for r in rows)


@pytest.mark.parametrize("model", [GeoGP, ProcrustesReplay, CartesianGP])
def test_dimensions_are_never_mixed(model, knot, demos):
    spatial = model().fit(knot)
    with pytest.raises(ValueError, match=r"shape \(T, 3\)"):
        spatial.predict(knot[:60, :2])
    planar = model().fit(demos["s"])
    with pytest.raises(ValueError, match=r"shape \(T, 2\)"):
        planar.predict(np.c_[demos["s"][:60], np.zeros(60)])


def test_peers_predict_in_3d(knot):
    T = Similarity(2.0, Rotation.from_euler("x", 1.0).as_matrix(), [0.0, 1.0, 0.0])
    replay = ProcrustesReplay().fit(knot).predict(T.apply(knot[:100]))
    assert replay.positions.shape == (len(knot) - 100, 3)
    assert np.allclose(replay.positions, T.apply(knot[100:]), atol=1e-9)
    cart = CartesianGP().fit(knot).predict(knot[:100], max_steps=20)
    assert cart.positions.shape == (20, 3) and cart.std.shape == (20, 3)
    assert cart.transform.dim == 3


def test_a_3d_library_classifies_saves_and_refuses_2d(tmp_path, demos):
    lib = SkillLibrary()
    shapes = {n: get_space_shape(n).points for n in ("helix", "trefoil_knot", "viviani")}
    for n, d in shapes.items():
        lib.add(n, d)
    assert lib.dim == 3
    T = Similarity(0.5, Rotation.from_euler("zy", [2.0, 0.7]).as_matrix(), [0.3, 0.3, 0.3])
    for n, d in shapes.items():
        skill, pred = lib.complete(T.apply(d[: len(d) // 2]))
        assert skill == n and pred.positions.shape[1] == 3
    with pytest.raises(ValueError, match="3-D skills"):
        lib.add("s", demos["s"])
    assert lib.names == list(shapes)
    path = tmp_path / "space.pt"
    lib.save(path)
    back = SkillLibrary.load(path)
    prompt = T.apply(shapes["viviani"][:80])
    assert np.array_equal(back.complete(prompt)[1].positions, lib.complete(prompt)[1].positions)


def test_the_paper_alignment_is_planar(knot):
    with pytest.raises(ValueError, match="planar"):
        GeoGP(preset="paper").fit(knot).predict(knot[:50])
