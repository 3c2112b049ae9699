import numpy as np
import pytest

from p2a import Similarity, SkillLibrary
from p2a.bench.distractors import distractors
from p2a.skills.index import SignatureIndex, signature


def test_signature_match_is_invariant_to_moving_turning_and_scaling():
    t = np.linspace(0, 2, 150)
    curve = np.c_[t, np.sin(3 * t) * 0.4]
    u = signature(curve, 16)
    assert np.isclose(np.linalg.norm(u), 1.0) and np.isclose(u.mean(), 0)
    v = signature(Similarity(3.7, -2.1, np.array([5.0, -1.0])).apply(curve), 16)
    assert np.isclose(abs(np.vdot(u, v)), 1.0)
    mirrored = signature(curve * [1, -1], 16)      # a reflection is not a similarity here
    assert abs(np.vdot(u, mirrored)) < 0.99
    assert not np.any(signature(np.zeros((5, 2)), 16))


def test_the_index_retrieves_the_skill_a_moved_prefix_came_from():
    demos = distractors(60, seed=5)
    index = SignatureIndex()
    for name, d in demos:
        index.add(name, d)
    T = Similarity(0.6, 1.2, np.array([0.3, 0.3]))
    hits = 0
    for name, d in demos[::6]:
        for f in (0.35, 0.6, 0.9):
            hits += index.query(T.apply(d[: int(f * len(d))]), 3)[0] == name
    assert hits == 30
    index.remove(demos[0][0])
    index.rename(demos[1][0], "renamed")
    assert len(index) == 59 and "renamed" in index.names and demos[0][0] not in index.names
    back = SignatureIndex.from_state(index.state())
    prompt = demos[7][1][:90]
    assert np.array_equal(back.match(prompt), index.match(prompt))


def test_a_large_library_classifies_from_its_index_and_keeps_it_in_the_checkpoint(tmp_path):
    demos = distractors(12, seed=9)
    lib = SkillLibrary(model={"train": False}, index={"above": 4, "candidates": 3})
    for name, d in demos:
        lib.add(name, d)
    target, demo = demos[5]
    prompt = Similarity(1.5, 0.4, np.array([0.1, 0.0])).apply(demo[:120])
    c = lib.classify(prompt)
    assert c.skill == target and len(c.scores) == 3 and target in c.scores
    assert np.isclose(sum(c.probabilities.values()), 1.0)
    full = SkillLibrary(model={"train": False})
    for name, d in demos:
        full.add(name, d)
    assert full.classify(prompt).skill == target and len(full.classify(prompt).scores) == 12
    lib.save(tmp_path / "lib.pt")
    back = SkillLibrary.load(tmp_path / "lib.pt")
    assert back.index_settings == lib.index_settings and back._index.names == lib.names
    assert back.classify(prompt).scores == c.scores
    lib.remove(target)
    assert target not in lib._index.names and lib.classify(prompt).skill != target
    with pytest.raises(ValueError, match="index"):
        SkillLibrary(index={"candidate": 3})
    before = lib._index.names
    with pytest.raises(ValueError):
        lib.add("bad", np.zeros((50, 2)))                # refused: neither library nor index change
    assert lib._index.names == before and "bad" not in lib


def test_a_name_of_several_curves_matches_by_its_best_curve_and_keeps_them_in_its_state():
    demos = distractors(8, seed=3)
    index = SignatureIndex()
    index.add("pair", [demos[0][1], demos[1][1]])
    for name, d in demos[2:]:
        index.add(name, d)
    assert index.rows == 8 and len(index) == 7
    prompt = Similarity(2.0, 0.7, np.array([0.5, 0.1])).apply(demos[1][1][:100])
    assert index.query(prompt, 1) == ["pair"]          # its second curve's prefix
    solo = SignatureIndex()
    solo.add("pair", demos[1][1])
    assert index.match(prompt)[0] == solo.match(prompt)[0]
    back = SignatureIndex.from_state(index.state())
    assert back.rows == 8 and np.array_equal(back.match(prompt), index.match(prompt))
    index.add("pair", demos[0][1])                     # replaced by one curve: the other goes
    assert index.rows == 7 and index.query(prompt, 1) != ["pair"]
    index.remove(demos[4][0])
    assert index.rows == 6 and index.names[0] == "pair"
    with pytest.raises(ValueError, match="do not match"):
        SignatureIndex.from_state({**back.state(), "owners": [0, 0, 1, 2, 3, 4, 5, 7]})


def test_a_learned_rendition_is_found_by_the_index_and_survives_the_checkpoint(tmp_path):
    demos = distractors(10, seed=11)
    lib = SkillLibrary(model={"train": False}, index={"above": 4, "candidates": 1})
    for name, d in demos[:8]:
        lib.add(name, d)
    first = demos[0][0]
    lib.learn(first, demos[9][1])                      # a rendition unlike the skill's first
    prompt = Similarity(1.3, -0.5, np.array([0.0, 0.2])).apply(demos[9][1][:110])
    assert lib.classify(prompt).best == first
    lib.save(tmp_path / "lib.pt")
    back = SkillLibrary.load(tmp_path / "lib.pt")
    assert back._index.rows == 9 and back.classify(prompt).scores == lib.classify(prompt).scores
    state = lib.state()                                # an index that signed first renditions only
    old = SignatureIndex()
    for name in lib.names:
        old.add(name, lib._demos[name][0])
    state["index"] = {**old.state(), "signatures": state["index"]["signatures"][:8]}
    assert SkillLibrary.from_state(state).classify(prompt).best == first   # re-signed on load
