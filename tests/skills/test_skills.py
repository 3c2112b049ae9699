import numpy as np
import pytest

from p2a import Similarity, SkillLibrary


@pytest.fixture(scope="module")
def library(demos):
    lib = SkillLibrary()
    for name, demo in demos.items():
        lib.add(name, demo)
    return lib


@pytest.mark.parametrize("frac", [0.3, 0.5])
def test_classifies_moved_partial_prompts(library, demos, frac):
    T = Similarity(0.6, 2.0, np.array([0.5, 0.5]))
    rng = np.random.default_rng(3)
    for name, demo in demos.items():
        k = int(frac * len(demo))
        prompt = T.apply(demo[:k]) + 2e-4 * rng.normal(size=(k, 2))
        c = library.classify(prompt)
        assert c.skill == name
        assert c.probabilities[name] == max(c.probabilities.values())
        assert sum(c.probabilities.values()) == pytest.approx(1.0)
        assert set(c.scores) == set(demos)


def test_scores_are_scale_free(library, demos):
    prompt = demos["alpha"][:80]
    a = library.classify(prompt).scores
    b = library.classify(7.0 * prompt - 3.0).scores
    assert all(a[n] == pytest.approx(b[n], rel=1e-6, abs=1e-12) for n in a)


def test_short_prompt_is_ambiguous(library, demos):
    """A short straight stroke fits the start of several skills; a longer prompt does not."""
    line = np.c_[np.linspace(0.0, 0.02, 12), np.zeros(12)]
    c = library.classify(line)
    assert c.ambiguous and max(c.probabilities.values()) < 0.9
    assert not library.classify(demos["treble_clef"][:170]).ambiguous


def test_prompt_before_two_skills_fork_is_ambiguous(demos):
    alpha = demos["alpha"]
    fork = np.vstack([alpha[:90], alpha[89] + np.c_[np.linspace(0, 0.1, 60), np.zeros(60)][1:]])
    lib = SkillLibrary()
    lib.add("alpha", alpha)
    lib.add("fork", fork)
    early = lib.classify(1.5 * alpha[:60])
    assert early.ambiguous
    assert abs(early.probabilities["alpha"] - early.probabilities["fork"]) < 0.2
    late = lib.classify(1.5 * alpha[:140])
    assert late.skill == "alpha" and not late.ambiguous


def test_complete_uses_the_classified_skill(library, demos):
    T = Similarity(1.3, -0.4, np.array([0.2, 0.0]))
    skill, pred = library.complete(T.apply(demos["heart"][:120]))
    assert skill == "heart" and pred.stop_reason == "converged"
    assert np.hypot(*(pred.positions[-1] - T.apply(demos["heart"][-1]))) < 0.01


def test_add_remove_rename_and_errors(demos):
    lib = SkillLibrary(model="paper")
    lib.add("a", demos["alpha"])
    lib.add("s", demos["s"])
    assert lib.names == ["a", "s"]
    with pytest.raises(ValueError, match="already exists"):
        lib.add("a", demos["s"])
    with pytest.raises(ValueError, match="too short"):
        lib.add("b", demos["s"][:5])
    assert lib.names == ["a", "s"]
    lib.rename("a", "alpha")
    assert lib.names == ["alpha", "s"]
    lib.remove("s")
    assert lib.names == ["alpha"]
    with pytest.raises(ValueError, match="unknown skill"):
        lib.remove("s")
    with pytest.raises(ValueError, match="unknown skill"):
        lib["nope"]
    with pytest.raises(ValueError, match="non-empty"):
        lib.add("", demos["s"])
    with pytest.raises(ValueError, match="empty"):
        SkillLibrary().classify(demos["s"][:50])
    with pytest.raises(ValueError, match="temperature"):
        SkillLibrary(temperature=0)
    with pytest.raises(ValueError, match="unknown SkillLibrary"):
        SkillLibrary.from_config({"tau": 1})
    assert SkillLibrary.from_config({"model": {"preset": "paper"}}).model_config.alignment == "paper"


# ------------------------------------------------------------------ skills of other predictors
def test_a_library_of_multi_reference_replays_learns_renames_and_removes(demos):
    from p2a.predictors import MultiReferenceReplay

    lib = SkillLibrary(model={"_target_": "p2a.predictors.multi_reference_replay.MultiReferenceReplay"})
    lib.add("s", demos["s"])
    lib.add("alpha", demos["alpha"])
    assert isinstance(lib["s"], MultiReferenceReplay) and lib.renditions("s") == 1
    # no learn(): the library refits the predictor on every rendition it holds
    assert lib.learn("s", 1.3 * demos["s"][::2]) == 2 and len(lib["s"].replays) == 2
    prompt = Similarity(2.0, 0.4, np.array([0.1, 0.2])).apply(1.3 * demos["s"][::2][:50])
    c = lib.classify(prompt)
    # its own alignment (the replays' Procrustes) scores it by its best rendition: the second
    assert c.skill == "s" and c.scores["s"] == pytest.approx(0.0, abs=1e-9)
    lib.rename("s", "ess")
    assert lib.classify(prompt).skill == "ess" and lib.renditions("ess") == 2
    lib.remove("ess")
    assert lib.names == ["alpha"] and lib.classify(demos["alpha"][:40]).skill == "alpha"


def test_a_library_refuses_what_is_no_predictor(demos):
    for bad in (42, {"_target_": "p2a.geometry.similarity.Similarity"}):
        with pytest.raises(ValueError, match="not a Predictor"):
            SkillLibrary(model=bad)
    with pytest.raises(ValueError, match="cannot build"):
        SkillLibrary(model={"_target_": "p2a.ProcrustesReplay", "no_such_setting": 1})
    with pytest.raises(ValueError, match="unknown GeoGP settings"):
        SkillLibrary(model={"_target_": "p2a.GeoGP", "no_such_setting": 1})


def test_a_geogp_instance_or_class_gives_a_geogp_library(demos):
    from p2a import GeoGP

    assert SkillLibrary(model=GeoGP(window=5)).model_config.window == 5
    assert SkillLibrary(model=GeoGP).model_config == SkillLibrary().model_config


def test_a_rotation_prior_tells_a_shape_from_itself_turned_over(tmp_path):
    """Fully rotation invariant, a "u" and the same curve turned by 180° (an "n") fit a
    prompt alike; with a rotation prior the upright one wins, and the prior travels in the
    checkpoint. A bad prior is refused."""
    t = np.linspace(0.0, np.pi, 120)
    u = np.c_[np.cos(t + np.pi), np.sin(t + np.pi)] * [1.0, 1.6]        # a "u", drawn left to right
    n = -u                                                            # the "n": u turned by 180°
    prompt = 0.7 * u + [0.2, 0.1]
    plain = SkillLibrary(open_set=None)
    upright = SkillLibrary(open_set=None, rotation_prior=0.05)
    for lib in (plain, upright):
        lib.add("u", u)
        lib.add("n", n)
    c = plain.classify(prompt)
    assert abs(c.scores["u"] - c.scores["n"]) < 1e-6          # invariant: one shape
    c = upright.classify(prompt)
    assert c.skill == "u" and c.scores["n"] - c.scores["u"] > 0.09    # 0.05 (1 - cos 180°)
    upright.save(tmp_path / "lib.pt")
    assert SkillLibrary.load(tmp_path / "lib.pt").rotation_prior == 0.05
    assert SkillLibrary.from_config({"rotation_prior": 0.02}).rotation_prior == 0.02
    for bad in (-1.0, float("nan"), True, "0.1"):
        with pytest.raises(ValueError, match="rotation_prior"):
            SkillLibrary(rotation_prior=bad)
