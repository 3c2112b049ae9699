"""SkillLibrary with skills and prompts of several strokes."""

from __future__ import annotations

import numpy as np
import pytest

from p2a import Drawing, Similarity, SkillLibrary
from p2a.datasets.demos import load_demo
from p2a.skills.library import UnknownPrompt


def _two(first: str, second: str, offset) -> Drawing:
    a, b = load_demo(first), load_demo(second)
    return Drawing([a, 0.6 * (b - b[0]) + a[-1] + offset], gaps=[0.3])


DRAWINGS = {"s+alpha": _two("s", "alpha", [0.04, 0.0]), "s+heart": _two("s", "heart", [0.0, 0.05]),
            "alpha+s": _two("alpha", "s", [0.03, 0.03])}
MOVE = Similarity(1.4, -0.6, [0.2, 0.1])


@pytest.fixture(scope="module")
def lib():
    lib = SkillLibrary()
    for name, d in DRAWINGS.items():
        lib.add(name, d)
    lib.add("heart", load_demo("heart"))
    return lib


@pytest.mark.parametrize("name", sorted(DRAWINGS))
def test_a_drawing_is_recognised_by_its_second_stroke(lib, name):
    d = DRAWINGS[name].moved(MOVE)
    prompt = Drawing([d.strokes[0], d.strokes[1][:len(d.strokes[1]) // 2]], d.gaps)
    c = lib.classify(prompt)
    assert c.committed and c.skill == name
    skill, pred = lib.complete(prompt)
    assert skill == name and len(pred.strokes) == 1 and pred.fits


def test_the_first_stroke_alone_is_ambiguous_between_skills_that_share_it(lib):
    prompt = DRAWINGS["s+alpha"].moved(MOVE).cut(0.3)
    c = lib.classify(prompt)
    assert c.best in ("s+alpha", "s+heart") and c.ambiguous and not c.committed


def test_a_one_stroke_prompt_still_finds_a_one_stroke_skill(lib):
    heart = MOVE.apply(load_demo("heart")[:120])
    c = lib.classify(heart)
    assert c.skill == "heart" and c.committed
    skill, pred = lib.complete(Drawing([heart]))
    assert skill == "heart" and pred.steps > 0


def test_extra_strokes_count_against_a_skill(lib):
    d = DRAWINGS["s+alpha"].moved(MOVE)
    three = Drawing([*d.strokes, d.strokes[1][:30] + 0.2], gaps=[0.3, 0.3])
    c = lib.classify(three)
    assert c.scores["s+alpha"] >= 0.1


def test_a_shape_not_in_the_library_is_unknown(lib):
    spiral = Drawing([MOVE.apply(load_demo("spiral")[:150])])      # still drawing it
    c = lib.classify(spiral)
    assert c.unknown and c.skill is None
    with pytest.raises(UnknownPrompt):
        lib.complete(spiral)


def test_a_finished_drawing_is_matched_in_its_own_stroke_order(lib):
    d = DRAWINGS["alpha+s"].moved(MOVE)
    swapped = Drawing([d.strokes[1][::-1], d.strokes[0]], d.gaps, lifted=True)
    c = lib.classify(swapped)
    assert c.best == "alpha+s" and c.scores["alpha+s"] < 0.01
    skill, pred = lib.complete(swapped)
    assert pred.steps == 0 and pred.info["strokes_left"] == 0


def test_a_library_of_drawings_saves_and_loads(lib, tmp_path):
    lib.save(tmp_path / "lib.pt")
    back = SkillLibrary.load(tmp_path / "lib.pt")
    assert back.names == lib.names and back.renditions("s+alpha") == 1
    prompt = DRAWINGS["alpha+s"].moved(MOVE).cut(0.7)
    a, b = lib.complete(prompt)[1], back.complete(prompt)[1]
    assert np.array_equal(a.positions, b.positions)


def test_learn_adds_a_rendition_of_a_drawing(lib):
    import copy

    mine = copy.deepcopy(lib)
    other = Drawing([1.1 * s for s in DRAWINGS["s+heart"].strokes], [0.5])
    assert mine.learn("s+heart", other) == 2 and lib.renditions("s+heart") == 1


def test_complete_reuses_the_match_classify_found(lib, monkeypatch):
    from p2a.model.strokes import StrokeSkill

    prompt = DRAWINGS["alpha+s"].moved(MOVE).cut(0.7)
    before = lib.complete(prompt)[1]
    calls = []
    match = StrokeSkill.match
    monkeypatch.setattr(StrokeSkill, "match", lambda self, p: calls.append(1) or match(self, p))
    skill, pred = lib.complete(prompt)
    assert len(calls) == len(lib.names)          # classify's, once per skill; none again
    assert np.array_equal(pred.positions, before.positions)
