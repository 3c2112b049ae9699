"""Commits among many skills (p2a.bench.few_shot.scale_rows), cut down: 60 skills, 2 shapes,
one prompt length. The outcomes of each (rule, K, fraction) add up to its prompts, the
rule-off rows are what a library without the rule returns, and a planted copy of a prompt's
own demo under another name is never counted as a correct commit."""

import numpy as np

from p2a import SkillLibrary
from p2a.bench.distractors import distractors
from p2a.bench.few_shot import scale_rows, summarise_scale
from p2a.datasets.lasa import load_shape

SHAPES = ["Angle", "Sshape"]
PLANTED = "distractor_copy_of_Angle_d3"
FIXED = {"train": False}   # fixed GP hyperparameters: quick fits, the same alignment


def _rows(open_set="default"):
    rivals = distractors(57) + [(PLANTED, load_shape("Angle")[3])]   # Angle's demo 3, renamed
    return scale_rows(lambda: SkillLibrary(model=FIXED, open_set=open_set), SHAPES, ks=[1, 3],
                      fractions=[0.7], rivals=rivals)


def test_counts_add_up_and_a_planted_copy_is_never_a_correct_commit():
    rows = _rows()
    table = summarise_scale(rows)
    assert [(s["open_set"], s["k"]) for s in table] == [("default", 1), ("default", 3),
                                                        ("none", 1), ("none", 3)]
    for s in table:
        assert s["skills"] == 60 and s["fraction"] == 0.7
        assert s["prompts"] == len(SHAPES) * (7 - s["k"])        # demos K .. 6 of each shape
        assert s["correct"] + s["wrong"] + s["no_commit"] == s["prompts"]
        assert s["unknown"] + s["ambiguous"] == s["no_commit"]
        assert np.isclose(s["correct_share"] + s["wrong_share"] + s["no_commit_share"], 1.0)
    for r in rows:
        assert r["correct"] + r["wrong"] + r["no_commit"] == 1
        assert r["correct"] == (r["skill"] == r["shape"]) and r["committed"] == (r["skill"] != "")
    planted = [r for r in rows if r["case"].startswith("Angle/r0/d3/")]
    assert len(planted) == 4 and all(r["best"] == PLANTED for r in planted)   # the copy fits best
    assert not any(r["correct"] for r in planted)
    assert all(r["wrong"] == (r["skill"] == PLANTED) for r in planted)


def test_the_rule_off_rows_are_a_library_without_the_rule():
    ruled = [r for r in _rows() if r["open_set"] == "none"]
    off = _rows(open_set=None)
    assert {r["open_set"] for r in off} == {"none"}
    keys = ("case", "k", "skill", "best", "correct", "wrong", "no_commit", "ambiguous")
    assert [[r[k] for k in keys] for r in ruled] == [[r[k] for k in keys] for r in off]


def test_rows_carry_the_top_two_scores_and_the_matched_fraction():
    rows = _rows()
    for r in rows:
        assert r["aligned"] == 60 and r["score_best"] <= r["score_second"]   # no index below 64
        assert r["second"] != r["best"] and 0.0 < r["matched"] <= 1.0
        assert np.isfinite(r["score_own"]) and r["score_own"] >= r["score_best"]
        assert (r["best"] == r["shape"]) == (r["score_own"] == r["score_best"])
    planted = [r for r in rows if r["case"].startswith("Angle/r0/d3/") and r["open_set"] == "none"]
    # the copy of the prompt's own demo fits best, its own skill worse
    assert all(r["best"] == PLANTED and r["score_best"] < r["score_own"] for r in planted)
