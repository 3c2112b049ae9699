"""Prompts shorter than the GP's window (3 … w − 1 samples): predicted, not refused.

GeoGP completes such a prompt's first window with the demonstration's own next samples
(``GeoGP._completed_rollout``). Measured on exact moved copies of the bundled demos' first
3–9 samples (``GeoGP()``): shape error of the rest 0.00003–0.0014 (treble clef and heart the
largest, as for their 10-sample prompts), equivariant to ~1e-11 of the size, every one
converged on the demo's end point.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from p2a import GeoGP, Similarity
from p2a.alignment.base import Alignment
from p2a.datasets.demos import demo_names, load_demo
from p2a.datasets.space_corpus import get_space_shape
from p2a.metrics import shape_error

SHORT = range(3, 10)                             # 3 … window − 1 samples (window 10)
PLACE = Similarity(1.5, 0.8, [0.3, 0.1])         # where a prompt is drawn
MOVE = Similarity(0.6, -2.2, [-1.1, 2.0])        # and a further move, for equivariance
PLACE_3D = Similarity(0.7, Rotation.from_euler("zyx", [40, -20, 65], degrees=True).as_matrix(),
                      [0.1, 0.2, 0.3])
MOVE_3D = Similarity(1.9, Rotation.from_euler("xyz", [10, 80, -30], degrees=True).as_matrix(),
                     [-2.0, 1.0, 0.5])
#: bound on the shape error of the rest from an exact copy of k ≥ 5 samples (measured ≤ 0.0014)
SHAPE_BOUND = 0.003


@pytest.fixture(scope="module")
def s_renditions():
    s = load_demo("s")
    warped = s + 0.004 * np.sin(np.linspace(0, 3 * np.pi, len(s)))[:, None]
    return [s, Similarity(0.7, 0.4, [0.2, -0.1]).apply(warped[::2]), 1.3 * s[3:]]


def _check_short(model, demo, place, move, k) -> tuple[float, float]:
    """Predict the exact copy ``place(demo[:k])``: a finite prediction and tube, equivariant
    under ``move``, stopped on the demo's end point about when the demo ends. Returns the
    shape error of the rest and the 95 % tube's half-width at the stop (demo units)."""
    prompt = place.apply(demo[:k])
    pred, moved = model.predict(prompt), model.predict(move.apply(prompt))
    tube = pred.tube(0.95)
    assert pred.steps > 0 and tube.shape == (pred.steps,)
    assert np.all(np.isfinite(pred.positions)) and np.all(np.isfinite(tube)) and np.all(tube > 0)
    assert pred.info["completed"] == model.config.window - k     # matched to k demo samples
    size = move.scale * place.scale * np.ptp(demo, axis=0).max()
    assert moved.steps == pred.steps and moved.stop_reason == pred.stop_reason
    assert np.abs(moved.positions - move.apply(pred.positions)).max() <= 1e-6 * size
    assert np.allclose(moved.tube(0.95), move.scale * tube, rtol=1e-6)
    assert pred.stop_reason == "converged" and abs(pred.steps - (len(demo) - k)) <= 5
    assert np.linalg.norm(pred.positions[-1] - place.apply(demo[-1])) <= pred.info["delta_d"]
    error = shape_error(place.apply(demo[k - 1:]), np.vstack([prompt[-1:], pred.positions]))
    return error, tube[-1] / place.scale


@pytest.mark.parametrize("name", demo_names())
def test_every_short_exact_prompt_of_a_demo_is_predicted(name):
    demo = load_demo(name)
    model = GeoGP().fit(demo)
    assert model.min_prompt == 3
    seen = {k: _check_short(model, demo, PLACE, MOVE, k) for k in SHORT}
    assert all(seen[k][0] < SHAPE_BOUND for k in SHORT if k >= 5), seen
    assert seen[3][1] > seen[9][1]          # the shorter prompt, the wider the tube at the stop


def test_short_prompts_of_a_space_curve_are_predicted():
    knot = get_space_shape("trefoil_knot").points
    model = GeoGP().fit(knot)
    errors = [_check_short(model, knot, PLACE_3D, MOVE_3D, k)[0] for k in SHORT]
    assert max(errors[2:]) < SHAPE_BOUND, errors


def test_short_prompts_of_a_skill_of_several_renditions(s_renditions):
    model = GeoGP().fit(s_renditions)
    s = s_renditions[0]
    for k in (3, 5, 9):
        prompt = PLACE.apply(s[:k])
        pred, moved = model.predict(prompt), model.predict(MOVE.apply(prompt))
        w = pred.info["rendition_weights"]
        assert len(w) == 3 and abs(sum(w) - 1) < 1e-12 and pred.stop_reason == "converged"
        assert pred.steps > 0.8 * (len(s) - k) and np.all(np.isfinite(pred.positions))
        assert np.all(np.isfinite(pred.tube(0.95))) and pred.tube(0.95).shape == (pred.steps,)
        size = MOVE.scale * PLACE.scale * np.ptp(s, axis=0).max()
        assert np.abs(moved.positions - MOVE.apply(pred.positions)).max() <= 1e-6 * size
        assert np.allclose(moved.tube(0.95), MOVE.scale * pred.tube(0.95), rtol=1e-6)
        for n in (1, 4, 30):               # a capped prediction begins the whole one
            head = model.predict(prompt, max_steps=n)
            assert head.steps == n and np.allclose(head.positions, pred.positions[:n], rtol=0,
                                                   atol=1e-12 * size)


def test_a_capped_short_prediction_is_the_head_of_the_whole_one():
    """Caps inside the completed samples (k = 4 completes 6) and past them, at the demo's
    pace and at another (a prompt drawn at half the demo's pace: every other sample)."""
    demo = load_demo("alpha")
    model = GeoGP().fit(demo)
    scale = PLACE.scale * np.ptp(demo, axis=0).max()
    for prompt in (PLACE.apply(demo[:4]), PLACE.apply(demo[:8:2])):
        whole = model.predict(prompt)
        assert whole.stop_reason == "converged" and whole.info["completed"] > 0
        for n in (1, 3, 6, 7, 20):
            head = model.predict(prompt, max_steps=n)
            assert head.steps == n and head.stop_reason == "max_steps"
            assert np.allclose(head.positions, whole.positions[:n], rtol=0, atol=1e-12 * scale)
            assert np.allclose(head.tube(0.95), whole.tube(0.95)[:n], rtol=1e-9, atol=0)


def test_too_short_and_still_prompts_are_refused(s_renditions):
    knot = get_space_shape("trefoil_knot").points
    demo = load_demo("alpha")
    for model, d in ((GeoGP().fit(demo), demo), (GeoGP().fit(s_renditions), s_renditions[0]),
                     (GeoGP().fit(knot), knot)):
        with pytest.raises(ValueError, match="prompt too short: 2 samples"):
            model.predict(d[:2])
        for k in SHORT:
            with pytest.raises(ValueError, match="does not move"):
                model.predict(np.repeat(d[5:6], k, axis=0))


def test_the_prompt_floor_is_three_or_the_configured_one():
    demo = load_demo("alpha")
    floor = GeoGP(min_prompt=6).fit(demo)
    assert floor.min_prompt == 6
    with pytest.raises(ValueError, match="5 samples, the model needs at least 6"):
        floor.predict(PLACE.apply(demo[:5]))
    assert floor.predict(PLACE.apply(demo[:6])).stop_reason == "converged"
    paper = GeoGP(preset="paper").fit(demo)    # its alignment reads a 3-sample start heading
    assert paper.min_prompt == 4
    with pytest.raises(ValueError, match="too short"):
        paper.predict(PLACE.apply(demo[:3]))
    pred = paper.predict(PLACE.apply(demo[:4]))
    assert pred.info["completed"] == 6 and np.all(np.isfinite(pred.positions))


def test_a_prompt_that_fills_the_window_is_predicted_as_before():
    """Prompts of ≥ window samples are not completed, and are predicted as before short
    prompts were accepted: as through a model whose floor is the window, and — with a given
    alignment, so that the numbers depend on no alignment's settings — as the code before
    gave them (pinned: one prompt at the demo's pace, one drawn slower and so not retimed)."""
    demo = load_demo("treble_clef")
    prompts = [PLACE.apply(demo[:10]), PLACE.apply(demo[:16]),
               PLACE.apply(np.stack([np.interp(np.linspace(0, 6, 12), np.arange(7), demo[:7, j])
                                     for j in range(2)], axis=1))]
    ours, floored = GeoGP().fit(demo), GeoGP(min_prompt=10).fit(demo)
    for prompt in prompts:
        a, b = ours.predict(prompt), floored.predict(prompt)
        assert a.info["completed"] == 0 and a.steps == b.steps and a.stop_reason == b.stop_reason
        assert np.array_equal(a.positions, b.positions) and np.array_equal(a.std, b.std)
        assert np.array_equal(a.tube(0.95), b.tube(0.95))
    alpha = load_demo("alpha")
    fixed = GeoGP(train=False).fit(alpha)
    slow = np.stack([np.interp(np.linspace(0, 6, 12), np.arange(7), alpha[:7, j]) for j in range(2)], axis=1)
    for prompt, L, pinned in ((PLACE.apply(alpha[:10]), 10, (159, 60.46868141399645, 0.23923731551386923)),
                              (PLACE.apply(slow), 7, (162, 61.95501128803769, 0.283419689872491))):
        pred = fixed.predict(prompt, alignment=Alignment(PLACE, 0.0, L))
        assert pred.info["completed"] == 0 and pred.stop_reason == "converged"
        assert pred.steps == pinned[0]      # the sum of positions and the tube at the stop:
        assert pred.positions.sum() == pytest.approx(pinned[1], rel=1e-7)   # 1e-7: other BLAS
        assert pred.tube(0.95)[-1] == pytest.approx(pinned[2], rel=1e-7)


def test_a_short_segment_prompt_at_the_demo_end_ends_there():
    """With segment alignment a short prompt may match the demo's last samples: the rest is
    the demo's own (fewer samples than the window needs), or nothing; one a little earlier
    lies within 2 δ_d of the end point, and its rollout is armed by the demo's path, so it
    stops there instead of running on to the step guard."""
    demo = load_demo("alpha")
    model = GeoGP(preset="segments").fit(demo)
    rest = model.predict(PLACE.apply(demo[-8:-3]))
    assert rest.info["matched_start"] == len(demo) - 8 and rest.stop_reason == "converged"
    assert rest.steps == 3 and np.allclose(rest.positions, PLACE.apply(demo[-3:]), rtol=0, atol=1e-12)
    ended = model.predict(PLACE.apply(demo[-5:]))
    assert ended.steps == 0 and ended.stop_reason == "converged" and ended.tube(0.95).shape == (0,)
    prompt = PLACE.apply(demo[-12:-6])
    near = model.predict(prompt)
    assert np.linalg.norm(prompt - PLACE.apply(demo[-1]), axis=1).max() < 2 * near.info["delta_d"]
    assert near.stop_reason == "converged" and near.steps <= 10
    assert np.linalg.norm(near.positions[-1] - PLACE.apply(demo[-1])) <= near.info["delta_d"]
