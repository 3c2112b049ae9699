"""Open-set recognition: a calibrated rule says when no skill of the library fits."""

import numpy as np
import pytest

from p2a import SkillLibrary
from p2a.bench.cases import make_cases
from p2a.datasets import lasa
from p2a.skills.open_set import OpenSetRule, fit_open_set, load_open_set


def test_rule_bands_and_fit():
    rng = np.random.default_rng(0)
    absent = np.c_[rng.uniform(0.01, 0.05, 400), rng.uniform(0, 1, 400)]
    absent[absent[:, 1] > 0.5, 0] += 0.02            # long prompts of absent shapes fit worse
    rule = fit_open_set(absent, [0.0, 0.5, 1.0], 0.02)
    lo, hi = rule.thresholds
    assert hi > lo > 0
    passed = np.mean([not rule.unknown(e, f) for e, f in absent])
    assert passed <= 0.03                              # about the quantile gets through
    assert rule.unknown(hi + 1e-6, 0.9) and not rule.unknown(hi - 1e-6, 1.5)
    with pytest.raises(ValueError, match="at least 20"):
        fit_open_set(absent[:5], [0.0, 1.0])


@pytest.mark.parametrize("bad", [dict(edges=[0.1, 1.0], thresholds=[0.1]),
                                 dict(edges=[0.0, 1.0], thresholds=[0.1, 0.2]),
                                 dict(edges=[0.0, 1.0], thresholds=[float("nan")])])
def test_bad_rules_are_refused(bad):
    with pytest.raises(ValueError, match="open-set"):
        OpenSetRule(**bad)


def test_an_unknown_bundled_name_lists_the_known_ones():
    known = r"known: \['default', 'people'\]"
    with pytest.raises(ValueError, match=r"no bundled open-set rule named 'nope'; " + known):
        load_open_set("nope")
    with pytest.raises(ValueError, match="known: .*'default'"):
        SkillLibrary(open_set="defualt")


@pytest.fixture(scope="module")
def library():
    known = ["Angle", "GShape", "Sshape", "WShape"]
    lib = SkillLibrary(open_set="default")
    for n in known:
        lib.add(n, lasa.load_shape(n)[0])
    return lib


def test_a_shape_not_in_the_library_is_unknown(library):
    """Nearly whole prompts (f = 0.9) of the other demonstrations of clearly different shapes are
    refused, and of known shapes committed to correctly (in aggregate, experiments.open_set:
    test half f = 0.9, 0 % of absent prompts and 97.6 % of known ones commit; a near shape
    such as Leaf_2 still passes as Angle in 2 of 6 prompts)."""
    for case in make_cases(["Snake", "CShape"], fractions=[0.9], jitter=[0.0005], max_targets=2):
        c = library.classify(case.prompt)
        assert c.unknown and c.skill is None and not c.committed and c.best in library
        with pytest.raises(ValueError, match="no skill of the library fits"):
            library.complete(case.prompt)
    for case in make_cases(["Sshape", "GShape"], fractions=[0.9], jitter=[0.0005], max_targets=2):
        c = library.classify(case.prompt)
        assert c.committed and c.skill == case.shape


def test_the_rule_travels_in_the_checkpoint(library, tmp_path):
    library.save(tmp_path / "lib.pt")
    back = SkillLibrary.load(tmp_path / "lib.pt")
    assert back.open_set == library.open_set == load_open_set("default")


def test_the_rule_is_on_by_default_and_none_turns_it_off(tmp_path):
    from p2a.datasets.demos import load_demo

    assert SkillLibrary().open_set == load_open_set("default")
    assert SkillLibrary.from_config({}).open_set == load_open_set("default")
    assert SkillLibrary(open_set=None).open_set is None
    assert SkillLibrary.from_config({"open_set": None}).open_set is None
    off = SkillLibrary(open_set=None)
    off.add("s", load_demo("s"))
    off.save(tmp_path / "off.pt")                          # saved with the rule off: kept off
    assert SkillLibrary.load(tmp_path / "off.pt").open_set is None
    state = off.state()
    del state["config"]["open_set"]                        # a checkpoint from before the rule
    assert SkillLibrary.from_state(state).open_set == load_open_set("default")


def test_the_default_library_says_unknown_for_an_absent_shape():
    """A heart prompt against a library of other shapes: unknown with the default rule
    (``complete`` refuses it and says which skill fits best); ``open_set=None`` commits it to
    one of the others."""
    from p2a.datasets.demos import load_demo
    from p2a.skills.library import UnknownPrompt

    on, off = SkillLibrary(), SkillLibrary(open_set=None)
    for lib in (on, off):
        for n in ("alpha", "s", "spiral"):
            lib.add(n, load_demo(n))
    for n in (100, 150, 200, 248):
        heart = 1.5 * load_demo("heart")[:n] + [0.1, -0.2]
        c, c_off = on.classify(heart), off.classify(heart)
        assert c.unknown and c.skill is None and not c.committed and c.best in on
        assert c_off.committed and c_off.skill == c.best and not c_off.unknown
        assert c.scores == c_off.scores and c.probabilities == c_off.probabilities
        with pytest.raises(UnknownPrompt, match="no skill of the library fits") as err:
            on.complete(heart)
        assert err.value.classification.best == c.best and isinstance(err.value, ValueError)
        skill, _ = off.complete(heart)
        assert skill == c.best


def test_at_one_rendition_the_rule_only_gates():
    """K = 1: where the default rule commits, classification and completion are bit-identical
    to the library without it (scores, probabilities, positions, tube)."""
    from p2a.datasets.demos import load_demo

    on, off = SkillLibrary(), SkillLibrary(open_set=None)
    for lib in (on, off):
        for n in ("alpha", "s", "heart"):
            lib.add(n, load_demo(n))
    committed = 0
    for n, k in (("s", 90), ("alpha", 120), ("heart", 150), ("heart", 40)):
        prompt = 1.3 * load_demo(n)[:k] + [0.05, 0.1]
        c, c_off = on.classify(prompt), off.classify(prompt)
        assert (c.scores, c.probabilities, c.ambiguous, c.best) == (
            c_off.scores, c_off.probabilities, c_off.ambiguous, c_off.best)
        if not c.committed:
            continue
        committed += 1
        (a, pa), (b, pb) = on.complete(prompt, max_steps=60), off.complete(prompt, max_steps=60)
        assert a == b == n
        np.testing.assert_array_equal(pa.positions, pb.positions)
        np.testing.assert_array_equal(pa.std, pb.std)
        np.testing.assert_array_equal(pa.tube(0.95), pb.tube(0.95))
    assert committed >= 3


def test_threshold_ceiling_is_the_best_any_per_band_thresholds_can_do():
    """The dynamic programme against trying every set of admitted absent prompts."""
    import itertools

    from p2a.skills.open_set import threshold_ceiling

    rng = np.random.default_rng(4)
    edges = [0.0, 0.3, 0.6, 1.0]
    for _ in range(30):
        absent = np.c_[rng.random(12) * 0.05, rng.random(12)]
        known = np.c_[rng.random(15) * 0.04, rng.random(15)]
        share = rng.choice([0.0, 0.1, 0.2])
        allowed = int(np.floor(share * len(absent) + 1e-9))
        band = lambda x: np.clip(np.searchsorted(edges, x[:, 1], side="right") - 1, 0, 2)  # noqa: E731
        brute = 0
        for admit in itertools.combinations(range(len(absent)), allowed):
            rest = np.delete(absent, list(admit), axis=0)
            t = np.array([rest[band(rest) == b, 0].min(initial=np.inf) for b in range(3)])
            brute = max(brute, int(np.sum(known[:, 0] < t[band(known)])))
        assert threshold_ceiling(absent, known, edges, share) == {"committed": brute,
                                                                  "allowed": allowed}
