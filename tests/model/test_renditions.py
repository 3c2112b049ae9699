"""Few-shot skills: several renditions per skill, combined predictions, learning from use."""

import numpy as np
import pytest

from p2a import GeoGP, SkillLibrary
from p2a.datasets.demos import load_demo
from p2a.geometry.similarity import Similarity
from p2a.model.renditions import rendition_weights


@pytest.fixture(scope="module")
def s_renditions():
    s = load_demo("s")
    warped = s + 0.004 * np.sin(np.linspace(0, 3 * np.pi, len(s)))[:, None]
    return [s, Similarity(0.7, 0.4, [0.2, -0.1]).apply(warped[::2]), 1.3 * s[3:]]


def test_one_rendition_in_a_list_is_the_single_demo_model_bit_for_bit():
    s = load_demo("s")
    prompt = Similarity(1.4, -0.6, [0.3, 0.1]).apply(s[:80])
    a, b = GeoGP().fit([s]).predict(prompt), GeoGP().fit(s).predict(prompt)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.tube(0.95), b.tube(0.95))
    assert a.info["score"] == b.info["score"] and not GeoGP().fit([s]).others


def test_bad_renditions_are_named_and_leave_the_model_as_it_was(s_renditions):
    model = GeoGP().fit(s_renditions)
    before = model.predict(s_renditions[0][:80]).positions
    nan = s_renditions[1].copy()
    nan[4, 1] = np.nan
    for bad, match in (([s_renditions[0], np.c_[s_renditions[0], s_renditions[0][:, :1]]],
                        "rendition 2 of 2 is 3-D, rendition 1 is 2-D"),
                       ([s_renditions[0], nan, s_renditions[2]], "rendition 2 of 3 contains NaN"),
                       ([s_renditions[0], s_renditions[1][:1]], "rendition 2 of 2 is too short"),
                       ([], "the list of renditions is empty")):
        with pytest.raises(ValueError, match=match):
            model.fit(bad)
    assert len(model.renditions) == 3
    assert np.array_equal(model.predict(s_renditions[0][:80]).positions, before)


def test_renditions_weigh_by_fit_and_stay_equivariant(s_renditions):
    model = GeoGP().fit(s_renditions)
    prompt = s_renditions[0][:90]
    pred = model.predict(prompt)
    w = pred.info["rendition_weights"]
    assert len(w) == 3 and abs(sum(w) - 1) < 1e-12
    assert np.argmax(w) in (0, 2)             # the prompt is rendition 1's own prefix (and 3's shape)
    T = Similarity(2.1, 1.1, [0.5, -0.3])
    moved = model.predict(T.apply(prompt))
    size = np.ptp(moved.positions, axis=0).max()
    assert np.abs(moved.positions - T.apply(pred.positions)).max() < 1e-6 * size
    assert np.allclose(moved.tube(0.95), T.scale * pred.tube(0.95), rtol=1e-6)
    assert pred.info["calibration"] == "few_shot_3"      # fitted on skills of 3 renditions
    assert rendition_weights([0.0, 0.05], 0.01)[0] > 0.99


def _all_rolled_out(model, prompt):
    """The combination of every rendition's own prediction (how predict combined them
    before it rolled out only the renditions that can count)."""
    from p2a.model.renditions import combine, expected_steps, rendition_calibration, tempo_misfit

    models = [model] + model.others
    preds = [m.predict_one(prompt) for m in models]
    left = [len(m.demo) - p.info["matched_start"] - p.info["matched_length"] for m, p in zip(models, preds)]
    spec = model.config.renditions
    rel = model.check_prompt(prompt) - model.check_prompt(prompt)[0]
    ranked = [p.info["score"] + spec["tempo_weight"] * tempo_misfit(
        rel, m.demo[p.info["matched_start"]:p.info["matched_start"] + p.info["matched_length"]])
        for m, p in zip(models, preds)]
    return combine(preds, prompt, spec["temperature"],
                   rendition_calibration(spec["calibration"], len(preds)), scores=ranked,
                   expected=expected_steps(left, [p.info["pace"] for p in preds]))


def _recorded(fn, calls: list, k: int):
    def recorded(*args, **kwargs):
        calls.append(k)
        return fn(*args, **kwargs)
    return recorded


def test_renditions_of_no_weight_are_not_rolled_out_and_change_nothing(s_renditions):
    heart = Similarity(0.9, 0.2, [0.1, 0.0]).apply(load_demo("heart"))
    model = GeoGP().fit(s_renditions[:2] + [heart])     # one rendition another shape
    models = [model] + model.others
    light = 0
    for prompt in (s_renditions[0][:90], Similarity(1.3, -0.4, [0.2, 0.1]).apply(s_renditions[0][:60]),
                   heart[:100]):
        rolled = []
        for k, m in enumerate(models):   # record which renditions are rolled out
            m._plan = _recorded(m._plan, rolled, k)
        pred = model.predict(prompt)
        for m in models:
            del m._plan                                     # the plain method again
        w = np.array(pred.info["rendition_weights"])
        assert rolled == [k for k in range(3) if w[k] > 1e-3 or k == np.argmax(w)]
        light += int(np.sum(w <= 1e-3))
        old = _all_rolled_out(model, prompt)
        # the rollouts kept are stepped together (p2a.model.batched): equal up to rounding
        size = np.ptp(old.positions, axis=0).max()
        assert pred.positions.shape == old.positions.shape and pred.stop_reason == old.stop_reason
        assert np.abs(pred.positions - old.positions).max() <= 1e-9 * size
        assert np.allclose(pred.std, old.std, rtol=1e-9, atol=1e-12)
        assert np.allclose(pred.tube(0.8), old.tube(0.8), rtol=1e-9, atol=1e-12 * size)
        assert pred.info["rendition_weights"] == old.info["rendition_weights"]
        assert pred.info["rendition"] == old.info["rendition"] and pred.steps == old.steps
    assert light >= 3           # the s prompts drop the heart, the heart prompt both s renditions


def test_checkpoints_carry_the_renditions(tmp_path, s_renditions):
    model = GeoGP().fit(s_renditions)
    model.save(tmp_path / "m.pt")
    back = GeoGP.load(tmp_path / "m.pt")
    assert len(back.renditions) == 3
    assert all(np.array_equal(a, b) for a, b in zip(back.renditions, model.renditions))
    prompt = s_renditions[0][:70]
    assert np.array_equal(back.predict(prompt).positions, model.predict(prompt).positions)
    single = GeoGP().fit(s_renditions[0]).state()
    assert "renditions" not in single                # a one-rendition checkpoint is as before
    assert len(GeoGP.from_state(single).renditions) == 1


def test_library_learns_a_rendition_and_scores_by_the_best_one(tmp_path):
    s, alpha = load_demo("s"), load_demo("alpha")
    lib = SkillLibrary()
    lib.add("alpha", alpha)
    lib.add("s", [s])
    other = Similarity(0.9, 0.8, [0.1, 0.1]).apply(np.vstack([s[:60], s[60:][::-1][1:]]))  # another stroke
    assert lib.learn("s", other) == 2 and lib.renditions("s") == 2
    c = lib.classify(Similarity(1.5, -0.3, [0.0, 0.2]).apply(other[:100]))
    assert c.skill == "s" and c.scores["s"] < 1e-6      # the second rendition explains it exactly
    with pytest.raises(ValueError, match="rendition 3 of 3"):
        lib.learn("s", np.zeros((3, 2)))
    with pytest.raises(ValueError, match="unknown skill 'heart'"):
        lib.learn("heart", s)
    assert lib.renditions("s") == 2
    lib.save(tmp_path / "lib.pt")
    assert SkillLibrary.load(tmp_path / "lib.pt").renditions("s") == 2


def test_a_skill_of_several_renditions_accepts_by_its_own_spread():
    from p2a.datasets.lasa import load_shape
    from p2a.skills.open_set import RenditionRule

    g = load_shape("GShape")
    prompt = Similarity(1.2, 0.5, [0.1, 0.0]).apply(g[4][:120])      # another demo of the shape
    tight = SkillLibrary(open_set="default", rendition_margin=1e-6)
    loose = SkillLibrary(open_set="default", rendition_margin=1e6)
    off = SkillLibrary(open_set=None, rendition_margin=1e-6)   # no open-set rule: no own rule either
    for lib in (tight, loose, off):
        lib.add("G", g[:3])
        lib.add("S", load_shape("Sshape")[0])
    rule = tight._rule("G")
    assert isinstance(rule, RenditionRule) and rule.scores.shape == (3, len(SkillLibrary.RULE_FRACTIONS))
    assert tight._rule("S") is None                      # one rendition: the bundled rule alone
    assert off.classify(prompt).committed and off.classify(prompt).skill == "G"
    assert loose.classify(prompt).committed               # within the bundled rule and its own
    c = tight.classify(prompt)
    assert c.unknown and c.skill is None and c.best == "G"   # beyond its own renditions' spread
    with pytest.raises(ValueError, match="no skill of the library fits"):
        tight.complete(prompt)
    tight.learn("G", g[3])                                  # a new rendition: the rule is redone
    assert tight._rule("G").scores.shape[0] == 4


def test_a_capped_prediction_of_several_renditions_begins_the_whole_one(s_renditions):
    """The takeover starts the arm on a capped prediction (its head) and keeps it only if the
    whole prediction begins with it: the combination must be causal."""
    heart = Similarity(0.9, 0.2, [0.1, 0.0]).apply(load_demo("heart"))
    three, dropping = GeoGP().fit(s_renditions), GeoGP().fit(s_renditions[:2] + [heart])
    for model, prompt in ((three, s_renditions[0][:90]),
                          (three, Similarity(1.3, -0.4, [0.2, 0.1]).apply(s_renditions[1][:40])),
                          (dropping, s_renditions[0][:90])):   # the heart's weight is below KEEP_WEIGHT
        whole = model.predict(prompt)
        assert whole.steps > 40 and len(set(np.round(whole.info["rendition_weights"], 3))) > 1
        for n in (1, 16, 40):
            head = model.predict(prompt, max_steps=n)
            assert head.steps == n and head.stop_reason == "max_steps"
            assert np.array_equal(head.positions, whole.positions[:n])
            # the GP's variances come from one batched solve, whose rounding (as for one
            # rendition) depends on how many samples it holds
            assert np.allclose(head.std, whole.std[:n], rtol=1e-12, atol=0)
            assert np.allclose(head.tube(0.95), whole.tube(0.95)[:n], rtol=1e-12, atol=0)


def test_each_tube_family_is_read_by_its_own_name_and_the_takeover_reads_the_repeats_one(s_renditions):
    from p2a.model.renditions import rendition_calibration
    from p2a.sim.takeover.setup import TAKEOVER_MODEL

    names = {(family, k): rendition_calibration(family, k).name
             for family in ("few_shot", "few_shot_repeat") for k in (2, 3, 4, 9)}
    assert names == {("few_shot", 2): "few_shot_2", ("few_shot", 3): "few_shot_3",
                     ("few_shot", 4): "few_shot_3", ("few_shot", 9): "few_shot_5",
                     ("few_shot_repeat", 2): "few_shot_repeat_2", ("few_shot_repeat", 3): "few_shot_repeat_3",
                     ("few_shot_repeat", 4): "few_shot_repeat_3", ("few_shot_repeat", 9): "few_shot_repeat_5"}
    prompt = Similarity(1.2, 0.3, [0.1, 0.0]).apply(s_renditions[0][:90])
    other = GeoGP().fit(s_renditions).predict(prompt)
    repeat = GeoGP(**TAKEOVER_MODEL).fit(s_renditions).predict(prompt)
    assert repeat.info["calibration"] == "few_shot_repeat_3" and other.info["calibration"] == "few_shot_3"
    assert np.array_equal(repeat.positions, other.positions)   # the tube alone differs
    assert np.median(repeat.tube(0.95)) < np.median(other.tube(0.95))


def test_a_skill_of_several_renditions_is_told_apart_by_a_ratio_of_scores_too(tmp_path):
    s = load_demo("s")
    near = s + 0.001 * np.sin(np.linspace(0, 2 * np.pi, len(s)))[:, None]   # a look-alike skill
    prompt = Similarity(1.3, 0.4, [0.1, 0.0]).apply(s[:100])
    seen = {}
    for reps in ([s], [s, 1.1 * s[::2]]):
        for ratio in (1.8, None):
            lib = SkillLibrary(model={"train": False}, rendition_ratio=ratio)
            lib.add("s", reps)
            lib.add("near", near)
            c = lib.classify(prompt)
            assert c.best == "s" and 0 < c.scores["near"] - c.scores["s"] < lib.ambiguity_margin
            seen[len(reps), ratio] = c.ambiguous
    # one rendition: the absolute margin alone, as before; several: the runner-up's score,
    # far above 1.8 × the best, tells them apart, unless the ratio is off
    assert seen == {(1, 1.8): True, (1, None): True, (2, 1.8): False, (2, None): True}
    lib.save(tmp_path / "lib.pt")                         # the last one: the ratio off
    back = SkillLibrary.load(tmp_path / "lib.pt")
    assert back.rendition_ratio is None and back.classify(prompt).ambiguous
    for bad in (0.5, 0.0, "x"):
        with pytest.raises(ValueError, match="rendition_ratio"):
            SkillLibrary(rendition_ratio=bad)


def test_a_skill_whose_second_rendition_beats_the_runner_up_commits(tmp_path):
    """Two renditions of ``s`` against a look-alike within the ambiguity margin: where the
    second rendition also fits the prompt better than the look-alike, the prompt commits;
    where it fits worse, or the rule is off, it stays ambiguous."""
    s = load_demo("s")
    t = np.linspace(0, 2 * np.pi, len(s))[:, None]
    near = s + 0.001 * np.sin(t)
    prompt = Similarity(1.3, 0.4, [0.1, 0.0]).apply(s[:100])
    seen = {}
    for warp in (0.0, 0.003):
        second = Similarity(1.1, -0.5, [0.2, 0.3]).apply(s + warp * np.sin(2 * t))
        for on in (True, False):
            lib = SkillLibrary(model={"train": False}, rendition_ratio=None, second_rendition=on)
            lib.add("s", [s, second])
            lib.add("near", near)
            c = lib.classify(prompt)
            assert c.best == "s" and 0 < c.scores["near"] - c.scores["s"] < lib.ambiguity_margin
            assert c.rendition_scores["s"] == sorted(c.rendition_scores["s"])
            assert c.rendition_scores["s"][0] == c.scores["s"] and len(c.rendition_scores["near"]) == 1
            seen[warp, on] = (c.rendition_scores["s"][1] < c.scores["near"], c.ambiguous)
    assert seen == {(0.0, True): (True, False), (0.0, False): (True, True),
                    (0.003, True): (False, True), (0.003, False): (False, True)}
    lib.save(tmp_path / "lib.pt")                         # the last one: the rule off
    assert SkillLibrary.load(tmp_path / "lib.pt").second_rendition is False
    assert SkillLibrary().second_rendition is False       # opt-in
    lib.second_rendition = True
    lib.save(tmp_path / "on.pt")
    assert SkillLibrary.load(tmp_path / "on.pt").second_rendition is True
    state = lib.state()
    del state["config"]["second_rendition"]               # a checkpoint from before the rule
    assert SkillLibrary.from_state(state).second_rendition is False
    for bad in ("yes", 1, None):
        with pytest.raises(ValueError, match="second_rendition"):
            SkillLibrary(second_rendition=bad)


def test_a_skill_of_several_renditions_may_have_its_own_ambiguity_margin(tmp_path):
    """``rendition_ambiguity_margin`` replaces ``ambiguity_margin`` only where the best skill
    has several renditions: a prompt whose best two skills are closer than the library's
    margin commits when they are farther apart than the rendition margin; a best skill of
    one rendition keeps the library's margin."""
    s = load_demo("s")
    near = s + 0.001 * np.sin(np.linspace(0, 2 * np.pi, len(s)))[:, None]   # a look-alike skill
    prompt = Similarity(1.3, 0.4, [0.1, 0.0]).apply(s[:100])
    seen = {}
    for reps in ([s], [s, 1.1 * s[::2]]):
        gap = None
        for factor in (None, 0.5, 2.0):
            lib = SkillLibrary(model={"train": False}, rendition_ratio=None)
            lib.add("s", reps)
            lib.add("near", near)
            if gap is None:
                c = lib.classify(prompt)
                gap = c.scores["near"] - c.scores["s"]
                assert c.best == "s" and 0 < gap < lib.ambiguity_margin and c.ambiguous
            lib.rendition_ambiguity_margin = None if factor is None else factor * gap
            seen[len(reps), factor] = lib.classify(prompt).ambiguous
    assert seen == {(1, None): True, (1, 0.5): True, (1, 2.0): True,
                    (2, None): True, (2, 0.5): False, (2, 2.0): True}
    assert SkillLibrary().rendition_ambiguity_margin is None          # opt-in
    lib.rendition_ambiguity_margin = 0.5 * gap
    lib.save(tmp_path / "lib.pt")
    back = SkillLibrary.load(tmp_path / "lib.pt")
    assert back.rendition_ambiguity_margin == 0.5 * gap and not back.classify(prompt).ambiguous
    state = lib.state()
    del state["config"]["rendition_ambiguity_margin"]     # a checkpoint from before the setting
    assert SkillLibrary.from_state(state).rendition_ambiguity_margin is None
    assert SkillLibrary.from_config({"rendition_ambiguity_margin": 0.001}).rendition_ambiguity_margin == 0.001
    for bad in (0.0, -0.001, "x", float("nan")):
        with pytest.raises(ValueError, match="rendition_ambiguity_margin"):
            SkillLibrary(rendition_ambiguity_margin=bad)


def test_tempo_misfit_reads_how_a_path_spends_its_time():
    from p2a.model.renditions import tempo_misfit

    u = np.linspace(0.0, 1.0, 120)
    curve = np.c_[np.cos(3 * u), np.sin(2 * u)]                     # sampled at a steady rate
    assert tempo_misfit(Similarity(0.3, 2.0, [5.0, -1.0]).apply(curve), curve) < 1e-12
    line = np.c_[u, 0 * u]
    assert tempo_misfit(line, line[::3]) < 1e-12                    # fewer samples, same tempo
    slow_start = np.c_[u ** 2, 0 * u]
    assert abs(tempo_misfit(slow_start, line) - 1 / 6) < 0.01      # mean |u² − u|
    assert tempo_misfit(line[:1], line) == tempo_misfit(line[:1], line[:1]) + 0.5   # no motion: 0s


def test_a_straight_prompt_follows_the_rendition_of_its_own_tempo():
    """A straight prompt fits every straight rendition alike; only its tempo says how much of
    the stroke it has drawn. Three renditions of one 1 m stroke: a slow start, steady, a fast
    start; the prompt is the slow one's first 40 % of samples, moved and scaled."""
    u = np.linspace(0.0, 1.0, 200)[:, None]
    renditions = [np.c_[x, 0.02 * x] for x in (u ** 2, u, 1 - (1 - u) ** 2)]
    T = Similarity(0.6, 0.9, [0.3, -0.2])
    prompt, truth = T.apply(renditions[0][:80]), T.apply(renditions[0][80:])
    preds = {w: GeoGP(renditions={"temperature": 0.01, "tempo_weight": w, "calibration": "few_shot"})
             .fit(renditions).predict(prompt) for w in (0.0, 0.3)}
    tempo = preds[0.3].info["tempo_misfits"]
    assert tempo[0] < 0.01 and min(tempo[1:]) > 0.1
    assert preds[0.3].info["rendition_weights"][0] > 0.98
    assert max(preds[0.0].info["rendition_weights"]) < 0.9      # by shape alone: no clear choice
    end = {w: np.linalg.norm(p.positions[-1] - truth[-1]) / T.scale for w, p in preds.items()}
    assert end[0.3] < 0.05 < end[0.0]                            # the stroke's end, in metres


def test_renditions_settings_take_the_default_tempo_weight_and_refuse_a_bad_one():
    from p2a.model.presets import PRESETS

    default = PRESETS["default"]["renditions"]["tempo_weight"]
    assert GeoGP(renditions={"temperature": 0.02, "calibration": "few_shot"}).config.renditions == {
        "temperature": 0.02, "tempo_weight": default, "calibration": "few_shot"}
    for bad in (-0.1, float("nan"), "0.3", True):
        with pytest.raises(ValueError, match="tempo_weight"):
            GeoGP(renditions={"temperature": 0.01, "tempo_weight": bad, "calibration": "few_shot"})
    with pytest.raises(ValueError, match="renditions must be"):
        GeoGP(renditions={"temperature": 0.01, "calibration": "few_shot", "tempo": 0.3})


def test_a_checkpoint_saved_before_the_tempo_weight_loads_with_the_default(s_renditions):
    model = GeoGP().fit(s_renditions)
    state = model.state()
    del state["config"]["renditions"]["tempo_weight"]       # as saved before the setting existed
    old = GeoGP.from_state(state)
    assert old.config.renditions == model.config.renditions
    prompt = s_renditions[0][:90]
    assert np.array_equal(old.predict(prompt).positions, model.predict(prompt).positions)


def _hand_prediction(prompt, positions, score, reason="converged"):
    """A rendition's prediction built by hand (as ``GeoGP.predict_one`` shapes it)."""
    from p2a.prediction import Prediction
    from p2a.uncertainty import TubeInputs, load_calibration

    positions = np.asarray(positions, float).reshape(-1, 2)
    spread = 0.001 * np.arange(1, len(positions) + 1)
    return Prediction(positions, np.full((len(positions), 3), 0.01), reason, Similarity(),
                      {"score": score, "residual": score}, TubeInputs.build(prompt, positions, score, spread),
                      load_calibration("default"))


def test_a_dominant_rendition_at_its_end_ends_the_combination():
    """The rendition of most weight predicts nothing (it is at its end); the only one that
    predicts steps weighs 0.0034, kept (above KEEP_WEIGHT) but not counting (below
    COUNT_WEIGHT): the combination is the dominant rendition's empty prediction, converged as
    it stopped, with the combination's details (it once raised a bare numpy ValueError)."""
    from p2a.model.renditions import COUNT_WEIGHT, KEEP_WEIGHT, combine, rendition_calibration

    prompt = np.c_[np.linspace(0.0, 0.1, 12), np.zeros(12)]
    scores = [0.0, -0.01 * np.log(0.0034 / 0.996), 0.1]     # weights 0.996, 0.0034, 5e-5
    ended = _hand_prediction(prompt, np.empty((0, 2)), scores[0])
    going = _hand_prediction(prompt, prompt[-1] + np.c_[0.01 * np.arange(1, 31), np.zeros(30)], scores[1],
                             "max_steps")
    cal = rendition_calibration("few_shot", 3)
    pred = combine([ended, going, None], prompt, 0.01, cal, scores=scores, expected=[1.0, 30.0, 5.0])
    w = pred.info["rendition_weights"]
    assert KEEP_WEIGHT < w[1] < COUNT_WEIGHT < 0.99 < w[0] and w[2] <= KEEP_WEIGHT
    assert pred.steps == 0 and pred.stop_reason == "converged" and pred.info["rendition"] == 0
    assert pred.tube(0.95).shape == (0,) and pred.std.shape == (0, 3)
    assert pred.info["between_std"].shape == (0,) and pred.info["calibration"] == cal.name
    for max_steps in (None, 5):                                # the same without expected lengths
        again = combine([ended, going, None], prompt, 0.01, cal, scores=scores, max_steps=max_steps)
        assert again.steps == 0 and again.stop_reason == "converged"
    # a counting rendition with steps still carries the combination, the ended one held out
    scores[1] = -0.01 * np.log(0.03 / 0.97)
    carried = combine([ended, going, None], prompt, 0.01, cal, scores=scores)
    assert carried.steps == 30 and carried.stop_reason == "max_steps"
    assert np.allclose(carried.positions, going.positions)


def test_a_skill_whose_dominant_rendition_has_ended_predicts_its_end():
    """Through ``GeoGP.predict``: the prompt is all of rendition 1 drawn at twice its pace
    (its rollout of one demo-pace step is no prompt-pace sample), rendition 2 runs on into a
    tail of its own; at a temperature that leaves rendition 2 weight 0.004 the prediction is
    rendition 1's end (this raised a bare numpy ValueError)."""
    from p2a.model.renditions import COUNT_WEIGHT, KEEP_WEIGHT

    s = load_demo("s")
    warped = s + 0.002 * np.sin(np.linspace(0, 3 * np.pi, len(s)))[:, None]
    tail = warped[-1] + np.arange(1, 41)[:, None] * (warped[-1] - warped[-2])
    reps = [s, np.vstack([warped, tail]), Similarity(0.8, 0.5, [0.1, 0.2]).apply(load_demo("heart"))]
    prompt = Similarity(1.2, 0.3, [0.1, 0.0]).apply(s[::2])
    model = GeoGP().fit(reps)
    w = np.array(model.predict(prompt).info["rendition_weights"])
    own = [m.predict_one(prompt).steps for m in [model] + model.others]
    assert np.argmax(w) == 0 and own[0] == 0 and own[1] > 0      # the case this test is about
    tau = -0.01 * np.log(w[1] / w[0]) / np.log(250)             # rendition 2 at 1/250 of rendition 1
    cold = GeoGP(renditions={"temperature": tau, "calibration": "few_shot"}).fit(reps)
    for max_steps in (None, 5):
        pred = cold.predict(prompt, max_steps=max_steps)
        v = pred.info["rendition_weights"]
        assert KEEP_WEIGHT < v[1] < COUNT_WEIGHT and v[2] <= KEEP_WEIGHT
        assert pred.steps == 0 and pred.stop_reason == "converged" and pred.info["rendition"] == 0
        assert pred.tube(0.95).shape == (0,) and pred.info["calibration"] == "few_shot_3"
