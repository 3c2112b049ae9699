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
