"""Whether a prompt fits its skill (Prediction.misfit / .fits) and mirrored skills
(GeoGP(reflections=True), improper similarities)."""

import pickle

import numpy as np
import pytest

from p2a import GeoGP, ProcrustesReplay, Similarity, SkillLibrary
from p2a.bench.cases import cut_index
from p2a.metrics import shape_error
from p2a.model.presets import PRESETS
from p2a.prediction import STOP_REASONS

NAMES = ("treble_clef", "alpha", "s", "spiral", "figure_eight", "heart")
MIRROR = np.array([1.0, -1.0])                     # tablet (y down) -> y up
MOVED = Similarity(1.4, 0.7, np.array([0.3, -0.1]))
NEW_KEYS = ("misfit_threshold", "mirror_check", "reflections")


@pytest.fixture(scope="module")
def fitted(demos):
    return {name: GeoGP().fit(demos[name]) for name in NAMES}


@pytest.fixture(scope="module")
def reflecting(demos):
    return {name: GeoGP(reflections=True).fit(demos[name]) for name in NAMES}


def prefix(demo, fraction):
    """The demo's first ``fraction`` of arc length and the rest, both moved by MOVED."""
    k = cut_index(demo, fraction, 12)
    return MOVED.apply(demo[:k]), MOVED.apply(demo[k:])


def mirrored(points):
    """``points`` mirrored (y -> -y) about MOVED's translation, so they stay in view."""
    return (points - MOVED.translation) * MIRROR + MOVED.translation


# --------------------------------------------------------------------------- the verdict
@pytest.mark.parametrize("fraction", [0.1, 0.3, 0.7])
@pytest.mark.parametrize("name", NAMES)
def test_a_mirrored_prompt_is_flagged_and_an_exact_moved_prefix_is_not(fitted, demos, name, fraction):
    """Every bundled demo, short to long prefixes: the exact moved prefix fits (misfit ~0),
    its mirror image does not (the mirror check: its mirror fits ~10^13 times better; measured
    on 9 fractions of every demo, 54 / 54 flagged); the stop reason is one of the usual."""
    model = fitted[name]
    prompt, _ = prefix(demos[name], fraction)
    good = model.predict(prompt)
    assert good.fits and good.misfit < 1e-9 and "misfit_note" not in good.info
    bad = model.predict(mirrored(prompt))
    assert not bad.fits and bad.stop_reason in STOP_REASONS + ("phase_end",)
    assert "mirrored" in bad.info["misfit_note"] and "reflections=True" in bad.info["misfit_note"]
    assert bad.info["mirror_misfit"] < 1e-9 < bad.misfit


def test_a_prompt_of_another_shape_is_flagged(fitted, demos):
    """Half of ``s`` against the ``alpha`` skill (misfit 0.13 > 0.06), and the reverse."""
    for skill, other in (("alpha", "s"), ("s", "alpha")):
        prompt, _ = prefix(demos[other], 0.5)
        pred = fitted[skill].predict(prompt)
        assert not pred.fits and pred.misfit > PRESETS["default"]["misfit_threshold"]
        assert pred.info["misfit_note"].startswith("the prompt")


def test_the_threshold_alone_flags_a_misfit_and_false_turns_the_checks_off(demos):
    demo = demos["alpha"]
    prompt, _ = prefix(demos["s"], 0.5)
    only = GeoGP(mirror_check=False).fit(demo).predict(prompt)
    assert not only.fits and "misfit_threshold" in only.info["misfit_note"]
    assert "mirror_misfit" not in only.info
    off = GeoGP(misfit_threshold=False, mirror_check=False).fit(demo).predict(prompt)
    assert off.fits and off.info["misfit_threshold"] is None and off.misfit == only.misfit
    loose = GeoGP(misfit_threshold=0.5, mirror_check=False).fit(demo).predict(prompt)
    assert loose.fits


def test_the_paper_preset_never_flags(demos):
    model = GeoGP("paper").fit(demos["alpha"])
    assert model.config.misfit_threshold is None and model.config.mirror_check is None
    prompt, _ = prefix(demos["alpha"], 0.5)
    assert model.predict(mirrored(prompt)).fits


def test_misfit_is_the_alignment_residual(fitted, demos):
    """For one rendition and for several (the best rendition's, as ``info["residual"]``);
    the peers judge no fit; a truncated prediction keeps the verdict."""
    prompt, _ = prefix(demos["alpha"], 0.4)
    for pred in (fitted["alpha"].predict(prompt), fitted["alpha"].predict(mirrored(prompt))):
        assert pred.misfit == pred.info["residual"]
        assert pred.truncated(3).fits == pred.fits and pred.truncated(3).misfit == pred.misfit
    few = GeoGP().fit([demos["alpha"], 1.2 * demos["alpha"][::2]])
    for p in (prompt, mirrored(prompt)):
        pred = few.predict(p)
        assert pred.misfit == pred.info["residual"] and "rendition" in pred.info
    assert not few.predict(mirrored(prompt)).fits and few.predict(prompt).fits
    replay = ProcrustesReplay().fit(demos["alpha"]).predict(mirrored(prompt))
    assert replay.fits and replay.misfit == replay.info["residual"]
    from p2a.prediction import Prediction

    bare = Prediction(np.zeros((2, 2)), np.zeros((2, 2)), "converged", Similarity())
    assert bare.fits and np.isnan(bare.misfit)


def test_a_mirrored_3d_prompt_is_flagged_and_predicted_with_reflections():
    """The trefoil knot is chiral: its mirror image (z -> -z) fits with misfit 0.037, below
    the threshold, but the mirror check flags it; with reflections it is completed."""
    from scipy.spatial.transform import Rotation

    from p2a.datasets.space_corpus import get_space_shape

    knot = get_space_shape("trefoil_knot").points
    T = Similarity(0.7, Rotation.from_euler("zyx", [40, -20, 65], degrees=True).as_matrix(),
                   [0.1, 0.2, 0.3])
    flip = np.array([1.0, 1.0, -1.0])
    prompt, truth = T.apply(knot[:100] * flip), T.apply(knot[100:] * flip)
    assert not GeoGP().fit(knot).predict(prompt).fits
    pred = GeoGP(reflections=True).fit(knot).predict(prompt)
    assert pred.fits and pred.transform.reflection and shape_error(truth, pred.positions) <= 0.01


# --------------------------------------------------------------------------- reflections
@pytest.mark.parametrize("fraction", [0.3, 0.5])
@pytest.mark.parametrize("name", NAMES)
def test_reflections_predict_a_mirrored_prompt(reflecting, fitted, demos, name, fraction):
    """An exact mirrored prefix: the rest within 1 % shape error, nothing flagged, an improper
    transform; the unmirrored prompt is predicted bit for bit as without reflections."""
    prompt, rest = prefix(demos[name], fraction)
    pred = reflecting[name].predict(mirrored(prompt))
    assert pred.fits and "misfit_note" not in pred.info and pred.info["reflected"]
    assert pred.transform.reflection and np.linalg.det(pred.transform.rotation) < 0
    assert shape_error(mirrored(rest), pred.positions) <= 0.01
    same = reflecting[name].predict(prompt)
    base = fitted[name].predict(prompt)
    assert not same.transform.reflection and same.stop_reason == base.stop_reason
    assert np.array_equal(same.positions, base.positions) and np.array_equal(same.std, base.std)


def test_a_library_with_reflections_recognises_and_completes_a_mirrored_prompt(demos):
    lib = SkillLibrary(model={"reflections": True})
    plain = SkillLibrary()
    for name in ("alpha", "s", "heart"):
        lib.add(name, demos[name])
        plain.add(name, demos[name])
    prompt, rest = prefix(demos["s"], 0.5)
    skill, pred = lib.complete(mirrored(prompt))
    assert skill == "s" and pred.fits and shape_error(mirrored(rest), pred.positions) <= 0.01
    assert plain.classify(mirrored(prompt)).skill is None          # unknown without reflections


def test_reflections_with_renditions(demos):
    s = demos["s"]
    model = GeoGP(reflections=True).fit([s, Similarity(0.8, 0.3, [0.1, 0.0]).apply(s[::2])])
    prompt, rest = prefix(s, 0.5)
    pred = model.predict(mirrored(prompt))
    assert pred.fits and pred.transform.reflection and shape_error(mirrored(rest), pred.positions) <= 0.02


# --------------------------------------------------------------------------- settings, checkpoints
def test_default_predictions_are_bit_identical_to_a_config_without_the_new_keys(fitted, demos):
    """A checkpoint saved before the settings existed loads with their defaults and predicts
    bit for bit as today's default (flags included); reflections=False is the default."""
    model = fitted["treble_clef"]
    state = model.state()
    for key in NEW_KEYS:
        del state["config"][key]
    old = GeoGP.from_state(state)
    assert old.config == model.config == GeoGP(reflections=False).config
    prompt, _ = prefix(demos["treble_clef"], 0.4)
    for p in (prompt, mirrored(prompt), prompt + 0.002 * np.sin(np.arange(len(prompt)))[:, None]):
        a, b = old.predict(p), model.predict(p)
        assert np.array_equal(a.positions, b.positions) and np.array_equal(a.std, b.std)
        assert a.stop_reason == b.stop_reason and a.fits == b.fits and a.misfit == b.misfit
    saved = model.state()["config"]
    assert saved["reflections"] is False
    assert saved["misfit_threshold"] == PRESETS["default"]["misfit_threshold"]
    assert GeoGP.from_state(GeoGP(reflections=True).fit(demos["alpha"]).state()).config.reflections


@pytest.mark.parametrize("key, bad", [
    ("misfit_threshold", 0), ("misfit_threshold", -0.1), ("misfit_threshold", float("nan")),
    ("misfit_threshold", float("inf")), ("misfit_threshold", "low"), ("misfit_threshold", True),
    ("mirror_check", {"ratio": 10.0}), ("mirror_check", {"ratio": 0.5, "floor": 0.0}),
    ("mirror_check", {"ratio": 10.0, "floor": -1.0}), ("mirror_check", {"ratio": True, "floor": 0.0}),
    ("mirror_check", {"ratio": 10.0, "floor": float("nan")}), ("mirror_check", "on"),
    ("mirror_check", True), ("reflections", "yes"), ("reflections", 1),
])
def test_bad_settings_raise_value_error_naming_them(key, bad):
    with pytest.raises(ValueError, match=key):
        GeoGP(**{key: bad})


# --------------------------------------------------------------------------- Similarity
def test_a_similarity_is_a_reflection_only_when_asked():
    flip = np.diag([1.0, -1.0])
    with pytest.raises(ValueError, match="proper rotation"):
        Similarity(1.0, flip)                                   # validation as before
    for bad in (np.eye(2), 0.3, np.diag([2.0, -1.0]), np.diag([1.0, 1.0, -1.0])[:2]):
        with pytest.raises(ValueError, match="reflection"):
            Similarity(1.0, bad, reflection=True)
    with pytest.raises(ValueError, match="reflection"):
        Similarity(1.0, flip, reflection="yes")
    assert not Similarity(2.0, 0.4).reflection and "reflection" not in Similarity(2.0, 0.4).as_dict()
    F = Similarity(2.0, flip, [1.0, 0.0], reflection=True)
    x = np.array([[0.3, 0.7], [-1.0, 2.0]])
    assert np.allclose(F.apply(x), 2.0 * x * MIRROR + [1.0, 0.0])
    assert np.allclose(F.inverse().apply(F.apply(x)), x) and F.inverse().reflection
    turned = Similarity(1.5, 0.8, [0.0, 1.0])
    assert turned.compose(F).reflection and F.compose(turned).reflection
    assert not F.compose(F).reflection and np.allclose(F.compose(F).apply(x), 4.0 * x + [3.0, 0.0])
    assert np.allclose(turned.compose(F).apply(x), turned.apply(F.apply(x)))
    back = pickle.loads(pickle.dumps(F))
    assert back.reflection and np.array_equal(back.rotation, F.rotation)
    assert F.as_dict()["reflection"] is True and "reflection=True" in repr(F)
    # a planar reflection's angle: R = rotation(angle) @ diag(1, -1)
    G = Similarity(1.0, 0.6).compose(Similarity(1.0, flip, reflection=True))
    assert G.angle == pytest.approx(0.6)
