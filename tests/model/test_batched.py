"""The rollout loop over lanes (p2a.model.batched): one lane as a rollout always was, several
stepped together as each would be alone (to rounding), and the library's reuse of classify's
alignments at K >= 2."""

import math

import numpy as np
import pytest

from p2a import GeoGP, SkillLibrary
from p2a.datasets import lasa
from p2a.datasets.demos import load_demo
from p2a.geometry import Similarity
from p2a.model.batched import RolloutLane, roll_out
from p2a.model.rollout import EndTest, FeatureStep, PositionDecoder, ReplayGuard, position_variance

PLACE = Similarity(1.3, 0.7, np.array([0.2, -0.1]))


def _reference(model, lane):
    """A rendition's rollout written out plainly, one FeatureStep call a sample: what
    GeoGP._rollout computed before rollouts ran as lanes."""
    c, w, gp, layout = model.config, model.config.window, model.gp, model.layout
    decoder, end = PositionDecoder(model.frame, lane.T), lane.T.apply(model.demo[-1])
    delta_d, delta_sigma = model._thresholds(lane.T)
    far = bool(np.any(np.linalg.norm(decoder.many(lane.hist) - end, axis=1) > 2 * delta_d))
    on = lane.guarded and lane.stop
    test = EndTest(delta_d, delta_sigma, armed=lane.armed or far, phase_at=model.end_phase, window=w,
                   at_closest=c.stop_at_closest, enabled=lane.stop, recover=c.stop_recover if on else None,
                   last_window=len(model.demo) - w - 1 if on and c.stop_phase_end else None)
    stepper = gp.predictor.stepper(lane.phase)
    guard = None if c.extrapolation_guard is None else ReplayGuard(model.frame, model.demo, w,
                                                                   **c.extrapolation_guard)
    step = FeatureStep(stepper, layout, gp.y_scale, gp.y_mean, c.renormalise, guard)
    zeta = list(layout.zeta(lane.hist))
    prev, inputs, xi, out, reason = lane.hist[-1].copy(), [], [], [], "max_steps"
    while len(out) < lane.steps:
        inputs.append(np.concatenate(zeta[-w:]))
        nxt, nearest = step(inputs[-1], prev)
        row = np.empty(layout.n_zeta)
        layout.zeta_one(nxt, prev, row)
        zeta.append(row)
        prev = nxt
        xi.append(nxt)
        out.append(decoder.one(nxt))
        verdict = test.step(math.dist(out[-1], end), delta_sigma, nearest)
        if verdict != EndTest.GO:
            if verdict == EndTest.STOP_BEFORE:
                out, xi, inputs = out[:-1], xi[:-1], inputs[:-1]
            reason = "converged"
            break
    h = len(out)
    if reason == "max_steps" and test.recovered is not None:
        h, reason = test.recovered + 1, "converged"
    elif reason == "max_steps" and test.phase_ended is not None:
        h, reason = test.phase_ended + 1, "phase_end"
    stds = np.sqrt(stepper.variance(np.array(inputs[:h]))) * gp.y_scale
    return np.array(out[:h]), stds, position_variance(stds, np.array(xi)[:h, 0], decoder.scale), reason


def _lanes(model, prompt, max_steps=None):
    return [m._plan(prompt, max_steps, True, None, None).lane for m in [model] + model.others]


@pytest.mark.parametrize("name", ["s", "alpha", "heart"])
def test_one_lane_is_the_plain_rollout_bit_for_bit(name):
    demo = load_demo(name)
    model = GeoGP().fit(demo)
    for f, cap in ((0.3, None), (0.6, None), (0.5, 25)):
        lane = _lanes(model, PLACE.apply(demo[:int(f * len(demo))]), cap)[0]
        got, want = roll_out([lane])[0], _reference(model, lane)
        assert got[3] == want[3]
        assert all(np.array_equal(a, b) for a, b in zip(got[:3], want[:3]))


def _close(got, want, size):
    assert got[3] == want[3] and got[0].shape == want[0].shape
    assert np.abs(got[0] - want[0]).max(initial=0.0) <= 1e-9 * size
    assert np.allclose(got[1], want[1], rtol=1e-9, atol=1e-15)
    assert np.allclose(got[2], want[2], rtol=1e-9, atol=1e-15 * size ** 2)


@pytest.mark.parametrize("shape", ["Angle", "Sshape", "Leaf_1"])
def test_lanes_stepped_together_are_each_rollout_alone(shape):
    demos = lasa.load_shape(shape)
    model = GeoGP().fit(demos[:3])
    size = float(np.ptp(demos[0], axis=0).max())
    for d, f, cap in ((4, 0.4, None), (5, 0.7, None), (6, 0.5, 40)):
        prompt = PLACE.apply(demos[d][:int(f * len(demos[d]))])
        lanes = [lane for lane in _lanes(model, prompt, cap) if lane is not None]
        together, alone = roll_out(lanes), [roll_out([lane])[0] for lane in lanes]
        for got, want in zip(together, alone):
            _close(got, want, PLACE.scale * size)


def test_omniglot_lanes_stepped_together_are_each_rollout_alone():
    from p2a.datasets.omniglot import load_omniglot

    drawings = load_omniglot().drawings(alphabet="Latin", character="character05")
    paths = [d.joined() for d in drawings[:4]]
    model = GeoGP("people").fit(paths[:3])
    lanes = [lane for lane in _lanes(model, paths[3][:len(paths[3]) // 2]) if lane is not None]
    assert len(lanes) >= 2
    size = float(np.ptp(paths[3], axis=0).max())
    for got, lane in zip(roll_out(lanes), lanes):
        _close(got, roll_out([lane])[0], size)


def test_a_lane_that_ends_early_changes_no_other():
    demo = load_demo("s")
    model = GeoGP().fit([demo, 1.2 * demo[::2]])
    prompt = PLACE.apply(demo[:80])
    long, short = _lanes(model, prompt)
    short.steps = 7                                       # ends long before the other lane
    both = roll_out([long, short])
    assert len(both[1][0]) == 7 and both[1][3] == "max_steps"
    assert len(both[0][0]) > 7
    _close(both[0], roll_out([long])[0], PLACE.scale * float(np.ptp(demo, axis=0).max()))
    _close(both[1], roll_out([short])[0], PLACE.scale * float(np.ptp(demo, axis=0).max()))


def test_lanes_off_the_fast_path_step_the_same_loop_one_by_one():
    demo = load_demo("alpha")
    model = GeoGP(ard=True).fit([demo, 0.8 * demo[3:]])   # ARD: not the isotropic fast path
    lanes = _lanes(model, PLACE.apply(demo[:70]))
    together = roll_out(lanes)
    for got, lane in zip(together, lanes):
        want = roll_out([lane])[0]
        assert got[3] == want[3] and all(np.array_equal(a, b) for a, b in zip(got[:3], want[:3]))


def test_lanes_of_other_configurations_are_refused():
    demo = load_demo("s")
    a, b = GeoGP().fit(demo), GeoGP(window=6).fit(demo)
    lanes = [RolloutLane(m, m.frame.encode(demo[:40]), Similarity(), 5) for m in (a, b)]
    with pytest.raises(ValueError, match="lane 2 steps another window"):
        roll_out(lanes)


def test_no_lanes_and_an_empty_lane():
    demo = load_demo("s")
    model = GeoGP().fit(demo)
    assert roll_out([]) == []
    lane = RolloutLane(model, model.frame.encode(demo[:40]), Similarity(), 0)
    positions, stds, pos_var, reason = roll_out([lane])[0]
    assert positions.shape == (0, 2) and stds.shape == (0, 3) and len(pos_var) == 0
    assert reason == "max_steps"


def test_library_reuses_every_renditions_alignment():
    demos = {n: lasa.load_shape(n)[:3] for n in ("Angle", "Sshape", "WShape")}
    lib = SkillLibrary(open_set=None)
    for n, d in demos.items():
        lib.add(n, d)
    prompt = PLACE.apply(lasa.load_shape("Sshape")[5][:110])
    c = lib.classify(prompt)
    found = c.alignment_for(c.skill)
    assert isinstance(found, list) and len(found) == 3
    assert found[int(np.argmin([a.score for a in found]))].score == c.scores[c.skill]
    skill = lib[c.skill]
    calls = []
    for m in [skill] + skill.others:        # count alignments complete would redo
        m.alignment.align = lambda demo, p, _f=m.alignment.align: calls.append(1) or _f(demo, p)
    name, pred = lib.complete(prompt)
    for m in [skill] + skill.others:
        del m.alignment.align
    # the one alignment left, if any, is the mirror check's of the mirrored prompt (fit_verdict)
    assert name == c.skill and len(calls) == int("mirror_misfit" in pred.info)
    again = skill.predict(prompt, alignment=found)
    assert np.array_equal(pred.positions, again.positions) and np.array_equal(pred.std, again.std)
    with pytest.raises(ValueError, match="list of as many alignments"):
        skill.predict(prompt, alignment=found[0])
