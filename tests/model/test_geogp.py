import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from p2a import CartesianGP, GeoGP, Similarity
from p2a.metrics import path_length, shape_error
from p2a.model.presets import PRESETS, config_from

similarities = st.builds(
    lambda s, a, x, y: Similarity(s, a, np.array([x, y])),
    st.floats(0.1, 10), st.floats(-np.pi, np.pi), st.floats(-5, 5), st.floats(-5, 5))


@pytest.fixture(scope="module")
def models(demos):
    demo = demos["treble_clef"]
    return {
        "paper": GeoGP(preset="paper").fit(demo),
        "default": GeoGP().fit(demo),
        "procrustes": GeoGP(preset="default").fit(demo),
        "trained": GeoGP(preset="default", train={"iterations": 20, "lr": 0.1}).fit(demo),
        "xi+dxi": GeoGP(features="xi+dxi", alignment="paper").fit(demo),
    }


def continuation_error(demo, k, T, pred):
    true = T.apply(demo[k - 1:])
    got = np.vstack([T.apply(demo[k - 1:k]), pred.positions])
    return shape_error(true, got)


# --------------------------------------------------------------------------- equivariance
@pytest.mark.parametrize("which", ["paper", "default", "procrustes", "trained", "xi+dxi"])
@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(T=similarities, frac=st.floats(0.2, 0.7), wobble=st.floats(0.0, 0.003))
def test_prediction_is_equivariant(models, demos, which, T, frac, wobble):
    """predict(T·prompt) == T·predict(prompt) to 1e-6 of the trajectory size, same steps."""
    demo = demos["treble_clef"]
    k = int(frac * len(demo))
    rng = np.random.default_rng(int(frac * 1e6))
    prompt = Similarity(0.8, 0.3, np.array([0.1, 0.2])).apply(demo[:k])
    prompt = prompt + wobble * rng.normal(size=prompt.shape)   # not an exact prefix
    model = models[which]
    base = model.predict(prompt, max_steps=250)
    moved = model.predict(T.apply(prompt), max_steps=250)
    size = T.scale * np.ptp(prompt, axis=0).max()
    assert moved.steps == base.steps and moved.stop_reason == base.stop_reason
    assert np.abs(moved.positions - T.apply(base.positions)).max() <= 1e-6 * size
    assert np.allclose(moved.std, base.std, atol=1e-9)
    assert moved.transform.scale == pytest.approx(T.scale * base.transform.scale, rel=1e-9)


# --------------------------------------------------------------------------- self-consistency
def test_self_consistency_moved_exact_prefix(demos):
    """A moved, rotated, scaled exact prefix (30–60 %) gives the rest back.

    Measured (``python -m experiments.core_checks``) with the default preset on the six bundled
    demos, prefixes 30/40/50/60 %: median shape error 0.42 % of the continuation's path length,
    worst 2.7 %."""
    errors = []
    T = Similarity(2.3, -1.1, np.array([0.4, 0.9]))
    for demo in demos.values():
        model = GeoGP(preset="default").fit(demo)
        for frac in (0.3, 0.4, 0.5, 0.6):
            k = int(frac * len(demo))
            errors.append(continuation_error(demo, k, T, model.predict(T.apply(demo[:k]))))
    assert np.median(errors) <= 0.01
    assert np.max(errors) <= 0.05


def test_stopping_rule_stops_near_the_demo_end(demos):
    """On moved exact half prefixes the rollout converges within 5 samples of the demo's length
    and within 3 % of the continuation's path length of the true end point (measured: −1…+4
    samples; end error 0.02–2.2 %, median 0.3 %)."""
    T = Similarity(0.5, 2.0, np.array([-1.0, 0.3]))
    for demo in demos.values():
        model = GeoGP(preset="default").fit(demo)
        k = len(demo) // 2
        pred = model.predict(T.apply(demo[:k]))
        assert pred.stop_reason == "converged"
        assert abs(pred.steps - (len(demo) - k)) <= 5
        end = T.apply(demo[-1])
        assert np.hypot(*(pred.positions[-1] - end)) <= 0.03 * T.scale * path_length(demo[k:])


def test_paper_stop_fires_inside_delta_d(demos):
    demo = demos["alpha"]
    model = GeoGP().fit(demo)
    pred = model.predict(demo[:80])
    assert pred.stop_reason == "converged"
    assert np.hypot(*(pred.positions[-1] - demo[-1])) <= pred.info["delta_d"]


def test_max_steps_is_respected(models, demos):
    demo = demos["treble_clef"]
    pred = models["paper"].predict(demo[:100], max_steps=7)
    assert pred.steps == 7 and pred.stop_reason == "max_steps"
    free = models["paper"].predict(demo[:100], max_steps=40, stop=False)
    assert free.steps == 40 and free.stop_reason == "max_steps"
    assert free.std.shape == (40, 3) and free.position_std.shape == (40,)
    assert np.all(np.diff(free.position_std) >= 0)


@settings(max_examples=10, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(T=similarities, frac=st.floats(0.15, 0.7), pace=st.sampled_from([0.8, 1.0, 1.3]),
       noise=st.sampled_from([0.0, 0.002]), cap=st.integers(1, 40))
def test_a_capped_prediction_is_the_head_of_the_whole_one(models, demos, T, frac, pace, noise,
                                                          cap):
    """predict(prompt, max_steps=n) is the first n samples of predict(prompt), positions and
    tube, for retimed and denoised prompts too: a takeover starts the arm on that head while
    it computes the rest (p2a.sim.takeover.continuation.plan_takeover)."""
    from p2a.datasets.demos import resample
    demo = demos["treble_clef"]
    prompt = resample(T.apply(demo[:int(frac * len(demo))]), pen_speed=0.04 * pace * T.scale)
    prompt = prompt + noise * T.scale * np.random.default_rng(cap).standard_normal(prompt.shape)
    model = models["default"]
    whole, head = model.predict(prompt), model.predict(prompt, max_steps=cap)
    n = min(cap, whole.steps)
    assert head.steps == n
    scale = T.scale * np.ptp(demo, axis=0).max()
    assert np.allclose(head.positions, whole.positions[:n], rtol=0, atol=1e-12 * scale)
    assert np.allclose(head.tube(0.95), whole.tube(0.95)[:n], rtol=1e-9, atol=0)


# --------------------------------------------------------------------------- the paper's claim
@pytest.mark.parametrize("kind", ["translation", "rotation", "scaling"])
@pytest.mark.parametrize("name, preset", [("alpha", "paper"), ("s", "paper"),
                                          ("treble_clef", "default")])
def test_geogp_beats_cartesian_gp_under_transforms(demos, kind, name, preset):
    """The paper's §IV-A: under translation, rotation and scaling the Cartesian GP fails where
    GeoGP does not. Both get the true horizon; GeoGP's mean error must be ≥ 5× lower.

    Measured (``python -m experiments.core_checks``; mean distance to the truth, half prompts):
    alpha, paper preset 1.0–1.7 mm vs Cartesian 64–122 mm; s 0.7–1.1 mm vs 34–182 mm; treble
    clef, default preset 2.1–3.3 mm vs 54–208 mm. (The paper preset on the long treble clef
    drifts: its predicted cos/sin leave the unit circle; the default preset puts them back.)"""
    demo = demos[name]
    T = {"translation": Similarity(1.0, 0.0, np.array([0.15, -0.1])),
         "rotation": Similarity(1.0, np.pi / 3, np.zeros(2)),
         "scaling": Similarity(1.6, 0.0, np.zeros(2))}[kind]
    k = len(demo) // 2
    H = len(demo) - k
    prompt, truth = T.apply(demo[:k]), T.apply(demo[k:])
    geo = GeoGP(preset=preset).fit(demo).predict(prompt, max_steps=H, stop=False)
    cart = CartesianGP().fit(demo).predict(prompt, max_steps=H, stop=False)
    e_geo = np.linalg.norm(geo.positions - truth, axis=1).mean()
    e_cart = np.linalg.norm(cart.positions - truth, axis=1).mean()
    assert e_cart >= 5 * e_geo, (e_geo, e_cart)


# --------------------------------------------------------------------------- config and input
def test_presets_and_config():
    from p2a import SkillLibrary
    best = config_from("default")
    assert best == config_from({}) == GeoGP().config == SkillLibrary().model_config
    assert config_from("paper") != best and config_from("paper").train is False
    assert GeoGP(config_from("paper")).config.stop_phase is None   # None is a setting here
    assert config_from("default").alignment["name"] == "procrustes"
    cfg = config_from({"_target_": "p2a.GeoGP", "preset": "default", "window": 8})
    assert cfg.window == 8 and cfg.standardise_targets == PRESETS["default"]["standardise_targets"]
    from omegaconf import OmegaConf
    m = GeoGP.from_config(OmegaConf.create({"alignment": {"name": "paper", "checkpoints": 4}}))
    assert m.alignment.checkpoints == 4
    for bad, msg in [({"window": 0}, "window"), ({"noise": 0}, "noise"),
                     ({"features": "polar"}, "features"), ({"wobble": 1}, "unknown GeoGP"),
                     ("best", "unknown GeoGP preset"), ({"alignment": "icp"}, "alignment"),
                     ({"stop_tolerance": -1}, "stop_tolerance"), (3, "mapping")]:
        with pytest.raises(ValueError, match=msg):
            GeoGP.from_config(bad)


@pytest.mark.parametrize("prompt, msg", [
    (np.zeros((20, 3)), "shape"),
    (np.full((20, 2), np.nan), "NaN"),
    (np.ones((20, 2)), "does not move"),
    (np.c_[np.arange(3.0), np.arange(3.0)], "too short"),   # the paper's heading needs 4
    ("abc", "numeric"),
])
def test_bad_prompts(models, prompt, msg):
    with pytest.raises(ValueError, match=msg):
        models["paper"].predict(prompt)


def test_bad_demo_leaves_model_unchanged(demos):
    model = GeoGP().fit(demos["s"])
    before = model.predict(demos["s"][:60], max_steps=5).positions
    for bad, msg in [(demos["s"][:12], "too short"), (np.ones((50, 2)), "does not move"),
                     (np.c_[demos["s"][:, 0], demos["s"][:, 1] * np.inf], "NaN or inf")]:
        with pytest.raises(ValueError, match=msg):
            model.fit(bad)
    assert np.array_equal(model.demo, demos["s"])
    assert np.array_equal(model.predict(demos["s"][:60], max_steps=5).positions, before)
    with pytest.raises(ValueError, match="not fitted"):
        GeoGP().predict(demos["s"][:60])
    with pytest.raises(ValueError, match="max_steps"):
        model.predict(demos["s"][:60], max_steps=0)


@pytest.mark.parametrize("speed", [0.5, 0.7, 1.0, 1.4, 2.0])
def test_prompt_drawn_at_another_pace_still_completes(demos, speed):
    """A prompt drawn slower or faster than the demo (resampled at another pen speed) is
    retimed to the demo's pace for the rollout; the end point comes back within 5 mm and the
    prediction is returned at the prompt's pace. The default preset's tempo prior admits
    paces from 1/4 to 4 times the demo's (before it admitted 1.5×, and 0.5 and 2 failed)."""
    from p2a.datasets.demos import resample
    demo = resample(demos["treble_clef"][::3], pen_speed=0.04)
    T = Similarity(0.7, -0.4, np.array([0.01, 0.0]))
    prompt = resample(T.apply(demo[:45]), pen_speed=0.028 * speed)
    pred = GeoGP().fit(demo).predict(prompt)
    assert pred.stop_reason == "converged"
    assert np.hypot(*(pred.positions[-1] - T.apply(demo[-1]))) < 0.005
    step = np.median(np.linalg.norm(np.diff(pred.positions, axis=0), axis=1))
    prompt_step = np.median(np.linalg.norm(np.diff(prompt, axis=0), axis=1))
    assert 0.5 < step / prompt_step < 2.0


def test_from_config_takes_the_hydra_model_group(demos):
    """GeoGP.from_config(cfg.model) with the project's own conf/model entries."""
    from pathlib import Path

    from hydra import compose, initialize_config_dir

    import experiments.benchmark  # noqa: F401  (registers the benchmark's schemas)

    conf = str(Path(__file__).resolve().parents[2] / "conf")
    with initialize_config_dir(config_dir=conf, version_base=None):
        default = compose(config_name="benchmark", overrides=["model=geogp"])
        paper = compose(config_name="benchmark", overrides=["model=geogp_paper"])
        matern = compose(config_name="benchmark", overrides=["model=geogp", "kernel=matern52_trained"])
    assert GeoGP.from_config(default.model).config == config_from("default")
    assert GeoGP.from_config(paper.model).config == config_from("paper")
    assert GeoGP.from_config(matern.model).config.kernel != "rbf"


def test_prompt_noise_is_measured_and_only_noisy_prompts_are_smoothed(demos):
    """The noise estimate recovers injected i.i.d. noise, is ~0 on an exact prefix (which is
    then predicted exactly as without denoising), and a noisy prompt is smoothed."""
    from p2a.model.rollout import prompt_noise
    demo = demos["treble_clef"]
    rng = np.random.default_rng(0)
    for sigma in (0.0002, 0.0005, 0.001):
        noisy = demo[:134] + sigma * rng.standard_normal((134, 2))
        assert prompt_noise(noisy, demo[:134]) == pytest.approx(sigma, rel=0.2)
    assert prompt_noise(demo[:134], demo[:134]) < 1e-5
    on, off = GeoGP().fit(demo), GeoGP(denoise=False).fit(demo)
    exact = Similarity(0.8, 0.4, np.array([0.1, 0.0])).apply(demo[:134])
    assert np.array_equal(on.predict(exact).positions, off.predict(exact).positions)
    noisy = exact + 0.0005 * rng.standard_normal(exact.shape)
    assert not np.array_equal(on.predict(noisy).positions, off.predict(noisy).positions)


def test_end_test_arms_waits_for_phase_and_stops_at_the_closest_approach():
    """The stopping rule on its own: unarmed it never stops; out of phase it goes on;
    at_closest stops before the first sample that moves away; enabled=False never stops."""
    from p2a.model.rollout import EndTest
    GO, STOP, BEFORE = EndTest.GO, EndTest.STOP, EndTest.STOP_BEFORE
    t = EndTest(1.0, 0.5, armed=False, phase_at=None, window=2, at_closest=False)
    assert t.step(0.5, 1.0, 0) == GO              # not yet armed: a closed shape's start
    assert t.step(2.5, 1.0, 0) == GO and t.armed  # left 2 δ_d: armed
    assert t.step(0.9, 1.0, 0) == STOP
    t = EndTest(1.0, 0.5, armed=True, phase_at=10, window=2, at_closest=False)
    assert t.step(0.5, 1.0, 3) == GO              # near the end point, but early in the demo
    assert t.step(0.5, 1.0, 8) == STOP            # 8 + window reaches the phase
    t = EndTest(1.0, 0.5, armed=True, phase_at=None, window=2, at_closest=True)
    assert [t.step(d, 1.0, 0) for d in (0.9, 0.4, 0.45)] == [GO, GO, BEFORE]
    t = EndTest(1.0, 0.5, armed=True, phase_at=None, window=2, at_closest=True)
    assert [t.step(d, 1.0, 0) for d in (0.9, 1.5)] == [GO, BEFORE]   # left the ball
    t = EndTest(1.0, 0.5, armed=True, phase_at=None, window=2, at_closest=False, enabled=False)
    assert t.step(0.1, 1.0, 0) == GO
    t = EndTest(1.0, 0.5, armed=False, phase_at=None, window=2, at_closest=True, recover=2.0)
    assert [t.step(d, 1.0, 0) for d in (1.5, 3.0, 1.8, 1.2, 1.6, 5.0)] == [GO] * 6
    assert t.recovered == 3               # the closest approach within 2 δ_d once armed
    for off in (None, 0):
        t = EndTest(1.0, 0.5, armed=True, phase_at=None, window=2, at_closest=True, recover=off)
        t.step(1.5, 1.0, 0)
        assert t.recovered is None        # no recover factor: nothing remembered


def test_a_converged_prediction_lands_on_the_demo_end_point(demos):
    """land_on_end: a converged rollout stopped inside the δ_d ball is finished by a straight
    approach to the demo's end point (mapped into the prompt frame), spaced like its last
    steps; without it the prediction stops at the closest approach, short of that point.
    The extra samples carry the last sample's std, and the cap on samples still holds."""
    from p2a.model.rollout import approach_end

    demo = demos["treble_clef"]
    T = Similarity(0.7, 0.4, np.array([0.3, -0.2]))
    prompt = T.apply(demo[:120]) + np.linspace(0.0, 2e-3, 120)[:, None] ** 2 * 100   # bent a little
    on, off = (GeoGP(land_on_end=flag).fit(demo).predict(prompt) for flag in (True, False))
    end = on.transform.apply(demo[-1])          # the end point in the found alignment
    assert on.stop_reason == off.stop_reason == "converged"
    assert np.linalg.norm(off.positions[-1] - end) > 1e-6
    assert np.allclose(on.positions[-1], end, atol=1e-12)
    n = len(off.positions)
    assert np.array_equal(on.positions[:n], off.positions) and len(on.positions) > n
    assert np.array_equal(on.std[n:], np.repeat(off.std[-1:], len(on.positions) - n, axis=0))
    steps = np.linalg.norm(np.diff(on.positions[n - 1:], axis=0), axis=1)
    assert steps.max() <= 1.5 * np.median(np.linalg.norm(np.diff(off.positions[-6:], axis=0), axis=1))
    capped = GeoGP(land_on_end=True).fit(demo).predict(prompt, max_steps=n + 1)
    assert capped.steps <= n + 1
    assert approach_end(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([3.0, 0.0]), room=0).shape == (0, 2)
    assert approach_end(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([9.0, 0.0]), room=2).tolist() \
        == [[5.0, 0.0], [9.0, 0.0]]
    assert GeoGP("paper").config.land_on_end is False


def test_a_rollout_that_runs_past_its_end_is_cut_back_to_the_closest_approach(demos):
    """stop_recover: a rollout that reaches the max_steps guard after passing its end point
    just outside δ_d (here: δ_d made tiny, so the rule never fires) is cut back to its
    closest approach — armed and in phase — and lands there; without it, or under a max_steps
    the caller set, it runs to the cap."""
    demo = demos["alpha"]
    prompt = demo[:60]
    free = dict(stop_tolerance=1e-9, land_on_end=False, stop_phase_end=False)
    ran = GeoGP(**free, stop_recover=0).fit(demo).predict(prompt)      # 0: off
    cut = GeoGP(**free, stop_recover=1e9).fit(demo).predict(prompt)
    assert ran.stop_reason == "max_steps" and cut.stop_reason == "converged"
    n = len(cut.positions)
    assert n < len(ran.positions) and np.array_equal(cut.positions, ran.positions[:n])
    d = np.linalg.norm(ran.positions - demo[-1], axis=1)
    assert d[n - 1] == d[n - 30:].min() == d[n - 30:n + 30].min()   # the closest approach
    capped = GeoGP(**free, stop_recover=1e9).fit(demo).predict(prompt, max_steps=len(ran.positions))
    assert capped.stop_reason == "max_steps"
    landed = GeoGP(stop_tolerance=1e-9, stop_recover=1e9).fit(demo).predict(prompt)
    assert np.allclose(landed.positions[-1], landed.transform.apply(demo[-1]), atol=1e-12)
    for bad in (0.5, -1, True, float("inf"), "2"):
        with pytest.raises(ValueError, match="stop_recover must be a factor >= 1"):
            GeoGP(stop_recover=bad)
    assert GeoGP().config.stop_recover == 2.0 and GeoGP("paper").config.stop_recover is None


def test_segments_preset_continues_a_mid_skill_prompt(demos):
    """GeoGP("segments"): a prompt that starts part-way through the skill is continued from
    the end of the segment it matches (the default, prefix-only, cannot)."""
    demo = demos["treble_clef"]
    T = Similarity(1.3, -0.7, np.array([0.2, 0.4]))
    prompt = T.apply(demo[60:140])
    seg = GeoGP("segments").fit(demo).predict(prompt)
    assert seg.info["matched_start"] == pytest.approx(60, abs=2)
    assert shape_error(T.apply(demo[139:]), np.vstack([T.apply(demo[139:140]), seg.positions])) < 0.02
    assert GeoGP().fit(demo).predict(prompt).info["matched_start"] == 0


def test_replay_guard_hands_the_step_to_the_demo_where_the_gp_doubts():
    """ReplayGuard on its own: no doubt keeps the GP's proposal and tracks its nearest window;
    full doubt is the demo's own step from the previous sample, the phase running on by one
    window per step; in between, the convex blend."""
    from p2a.geometry.similarity import rotation
    from p2a.model.features import FeatureFrame
    from p2a.model.rollout import ReplayGuard

    t = np.linspace(0.0, 1.0, 30)
    demo = np.c_[t, 0.3 * t ** 2]
    frame = FeatureFrame(demo[0], rotation(0.0), 1.0)
    guard = ReplayGuard(frame, demo, window=3, full_at=0.1, track_below=0.05, ignore_below=0.01)
    prev = frame.encode(demo[6:7])[0]
    proposal = prev + 0.01
    nxt, phase = guard(prev, proposal, 0.0, 4)
    assert np.array_equal(nxt, proposal) and phase == 4
    nxt, phase = guard(prev, proposal, 0.5, 17)        # doubt: the phase runs on from 4
    assert phase == 5 and np.allclose(frame.decode(np.array([nxt]))[0], demo[6] + demo[8] - demo[7])
    assert guard(prev, proposal, 0.01, 5) == (proposal, 5)    # below ignore_below: the GP's
    half, _ = ReplayGuard(frame, demo, 3, 0.1, 0.05, 0.0)(prev, proposal, 0.05, 4)
    replay = frame.encode((demo[6] + demo[7] - demo[6])[None])[0]
    assert np.allclose(half, 0.5 * proposal + 0.5 * replay)
    end = ReplayGuard(frame, demo, 3, 0.1, 0.05, 0.0)
    for _ in range(40):                                # never past the last window
        _, phase = end(prev, proposal, 1.0, 25)
    assert phase == len(demo) - 1 - 3


def test_the_guard_keeps_a_rollout_that_leaves_the_demos_windows_on_the_shape():
    """A warped repeat of the limaçon (largest offset 2 % of its diagonal) cut at 30 %: the
    GP's rollout leaves the demo's windows at the inner loop and, without the guard, drifts
    on its prior mean to the step guard; with it, the demo's steps carry it through and it
    stops at the end. An exact prefix stays on the demo's windows and is as exact either
    way."""
    from p2a.bench.repeats import repeat_cases
    from p2a.datasets.corpus import get_shape

    demo = get_shape("limacon").points
    case = repeat_cases([("limacon", demo)], [0.3], [0.0], warps=[0.02])[0]
    guarded, free = GeoGP().fit(demo), GeoGP(extrapolation_guard=False).fit(demo)
    on, off = guarded.predict(case.prompt), free.predict(case.prompt)
    assert on.stop_reason == "converged" and shape_error(case.truth, on.positions) < 0.03
    assert off.stop_reason == "max_steps" and shape_error(case.truth, off.positions) > 0.1
    T = Similarity(1.7, 2.0, np.array([0.4, -0.3]))
    truth = T.apply(demo[90:])
    for exact in (m.predict(T.apply(demo[:90])) for m in (guarded, free)):
        assert exact.steps == len(truth) and shape_error(truth, exact.positions) < 2e-3
    assert guarded.config.extrapolation_guard == PRESETS["default"]["extrapolation_guard"]
    assert GeoGP("paper").config.extrapolation_guard is None
    ok = {"ignore_below": 0.002, "track_below": 0.02, "full_at": 0.03}
    for bad in ({**ok, "full_at": 0.0}, {**ok, "full_at": 2.0}, {**ok, "ignore_below": 0.05},
                {"full_at": 0.03}, "on"):
        with pytest.raises(ValueError, match="extrapolation_guard"):
            GeoGP(extrapolation_guard=bad)
