"""The signature index ranks with the library's tempo prior, and among many skills a best skill
of several renditions commits on a finer margin (``index["margin"]``)."""

import numpy as np
import pytest

from p2a import GeoGP, Similarity, SkillLibrary
from p2a.bench.cases import make_cases
from p2a.bench.distractors import distractors
from p2a.datasets.lasa import load_shape
from p2a.skills.index import SignatureIndex, TempoPrior

TEMPO = TempoPrior.of(GeoGP().alignment)


def _indexes(shape: str):
    """The index of 20 prefixes ranked by fit alone, and the default one, over ``shape``'s
    demo 0 among 150 distractors."""
    old, new = SignatureIndex(16, 20), SignatureIndex()
    for index in (old, new):
        index.add(shape, load_shape(shape)[0])
        for name, d in distractors(150, seed=2):
            index.add(name, d)
    return old, new


@pytest.mark.parametrize("shape,demo,fraction", [("Zshape", 5, 0.3), ("Angle", 1, 0.5)])
def test_the_tempo_prior_finds_a_prompt_that_a_blown_up_short_prefix_outranked(shape, demo, fraction):
    case = next(c for c in make_cases([shape], (fraction,), (0.0005,), seed=0) if c.demo == demo)
    old, new = _indexes(shape)
    assert shape not in old.query(case.prompt, 10)            # fit alone: short prefixes win
    assert new.query(case.prompt, 2, TEMPO)[:2].count(shape) == 1
    assert shape in new.query(case.prompt, 2, TEMPO)


def test_the_prior_is_the_alignments_and_an_index_without_prefix_ends_ranks_by_fit():
    assert TEMPO == TempoPrior(1.5, 0.3, 2.0)
    assert TempoPrior.of(None) is None
    assert TempoPrior.of(GeoGP(alignment={"name": "procrustes"}).alignment) is None
    fit = np.array([0.01])
    assert TEMPO.cost(fit, np.array([100]), 100)[0] == 0.01          # the prompt's own pace
    assert TEMPO.cost(fit, np.array([140]), 100)[0] > 0.01
    assert np.isclose(TEMPO.cost(fit, np.array([900]), 100)[0], 0.02 + 0.3 * np.log(1.5) ** 2)
    old, new = _indexes("Zshape")
    state = new.state()
    assert np.asarray(state["ends"]).shape == (151, 40)
    del state["ends"]                                       # a state from before the prefix ends
    back = SignatureIndex.from_state(state)
    prompt = load_shape("Zshape")[3][:70]
    assert not back.paced and np.array_equal(back.match(prompt, TEMPO), new.match(prompt))
    assert not np.array_equal(new.match(prompt, TEMPO), new.match(prompt))
    back.add("more", load_shape("Sshape")[0])                # still ranks by fit alone
    assert not back.paced and back.rows == 152


def _library(margin, above=4):
    lib = SkillLibrary(model={"train": False}, open_set=None, ambiguity_margin=1.0, rendition_ratio=None,
                       index={"above": above, "candidates": 4, "margin": margin})
    lib.add("S", list(load_shape("Sshape")[:3]))
    for name, d in distractors(6, seed=4):
        lib.add(name, d)
    return lib


def test_among_many_skills_a_skill_of_several_renditions_commits_on_the_index_margin(tmp_path):
    prompt = Similarity(1.4, 0.8, np.array([0.1, 0.0])).apply(load_shape("Sshape")[5][:120])
    c = _library(None).classify(prompt)
    assert c.best == "S" and c.ambiguous                    # within ambiguity_margin 1.0
    gap = sorted(c.scores.values())[1] - c.scores["S"]
    assert 0 < gap < 1.0
    lib = _library(gap / 2)
    c = lib.classify(prompt)
    assert c.committed and c.skill == "S" and len(c.scores) == 4
    assert _library(gap * 2).classify(prompt).ambiguous
    assert _library(gap / 2, above=100).classify(prompt).ambiguous   # a small library: unchanged
    one = _library(gap / 2)
    one.add("S", load_shape("Sshape")[0], replace=True)      # a best skill of one rendition
    assert one.classify(prompt).ambiguous
    lib.save(tmp_path / "lib.pt")
    back = SkillLibrary.load(tmp_path / "lib.pt")
    assert back.index_settings["margin"] == gap / 2 and back.classify(prompt).committed
    state = lib.state()
    state["config"]["index"] = {k: v for k, v in state["config"]["index"].items() if k != "margin"}
    del state["index"]["ends"]                                 # an older checkpoint
    old = SkillLibrary.from_state(state)
    assert old.index_settings["margin"] == 0.0005 and old._index.paced   # re-signed on load
    with pytest.raises(ValueError, match="margin"):
        SkillLibrary(index={"margin": 0.0})
