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
