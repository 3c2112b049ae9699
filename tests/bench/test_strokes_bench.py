"""The protocols of drawings of several strokes: their cases, their metrics and their summaries."""

import numpy as np
import pytest

from p2a import GeoGP
from p2a.bench.strokes import (
    exact_cases,
    exact_row,
    joined_error,
    people_cases,
    people_rows,
    recognition_cases,
    rest_of,
    stroke_error,
    summarise_exact,
    summarise_people,
    summarise_recognition,
    template_drawer,
)
from p2a.datasets.omniglot import load_omniglot
from p2a.drawing import Drawing


@pytest.fixture(scope="module")
def data():
    return load_omniglot()


def _whole(case) -> list[np.ndarray]:
    """The moved drawing a case was cut from, put back together from its prompt and truth."""
    strokes = list(case.prompt.strokes)
    rest = list(case.truth)
    if case.prompt.lifted:
        return strokes + rest[1:]
    return strokes[:-1] + [np.vstack([strokes[-1], rest[0]])] + rest[1:]


def test_exact_cases_are_the_template_moved_and_cut_at_fractions_and_at_every_lift(data):
    cases = exact_cases(data, "dev", fractions=[0.5], alphabets=["Latin"], limit=3, words=False)
    demos = {c.character: c.demo for c in cases}
    assert len(demos) == 3 and all(d.n_strokes >= 2 and len(d.strokes[0]) >= 15 for d in demos.values())
    for c in cases:
        moved = c.demo.moved(c.similarity)
        assert all(np.allclose(a, b) for a, b in zip(_whole(c), moved.strokes))
        assert len(_whole(c)) == moved.n_strokes
        if c.cut.startswith("lift"):
            i = int(c.cut.split()[1])
            assert c.prompt.lifted and c.prompt.n_strokes == i and len(c.truth[0]) == 0
            # Drawing.cut at the lift's share of the inked length gives the same prompt
            assert moved.cut(c.fraction) == c.prompt
    lifts = sum(c.cut.startswith("lift") for c in cases)
    assert lifts == sum(d.n_strokes - 1 for d in demos.values())


def test_the_template_is_the_first_drawer_with_several_strokes_and_a_long_first_one(data):
    d = template_drawer(data, "Latin", "character01", first=1)
    assert d.drawer == 6 and d.n_strokes >= 2 and len(d.strokes(20.0)[0]) >= 15
    assert template_drawer(data, "Latin", "character01", first=1, skip={6}).drawer != 6


def test_rest_of_a_cut_inside_a_stroke_and_at_a_lift():
    bar = np.c_[np.arange(6.0), np.zeros(6)]
    d = Drawing([bar, bar + [0, 2], bar[:1] + [0, 4]], gaps=[0.1, 0.2])
    inside = rest_of(d, d.cut(0.3))
    assert [len(s) for s in inside] == [6 - len(d.cut(0.3).strokes[-1]), 6, 1]
    assert d.cut(0.5).lifted and [len(s) for s in rest_of(d, d.cut(0.5))] == [0, 6, 1]
    lift = rest_of(d, Drawing(d.strokes[:1], lifted=True))
    assert [len(s) for s in lift] == [0, 6, 1]


def test_stroke_error_is_zero_for_the_truth_and_weighs_strokes_by_their_length():
    bar = np.c_[np.linspace(0, 1, 11), np.zeros(11)]
    truth = [np.zeros((0, 2)), bar, 3 * bar]
    assert stroke_error([0.0, -1.0], truth, truth) == (0.0, True)
    off = [np.zeros((0, 2)), bar + [0, 0.4], 3 * bar]   # stroke 1 (length 1) 0.4 off
    err, right = stroke_error([0.0, -1.0], truth, off)
    assert right and err == pytest.approx(0.4 / 4)
    # a stroke missing: the counts differ, the joined error stands in
    err, right = stroke_error([0.0, -1.0], truth, truth[:2])
    assert not right and err == pytest.approx(joined_error([0.0, -1.0], truth, truth[:2]))


def test_an_exact_copy_is_predicted_exactly_with_its_stroke_count(data):
    cases = exact_cases(data, "dev", fractions=[0.5], alphabets=["Greek"], limit=2, words=False)
    model = GeoGP(preset="people").fit(cases[0].demo)
    rows = [exact_row(model, c) for c in cases if c.demo is cases[0].demo]
    assert rows and all(r["error"] == "" and r["strokes_right"] for r in rows)
    assert max(r["shape_error"] for r in rows) < 1e-3


def test_a_failed_case_is_recorded_and_counted_never_right(data):
    case = exact_cases(data, "dev", fractions=[0.5], alphabets=["Greek"], limit=1, words=False)[0]
    row = exact_row(ValueError("no fit"), case)
    assert row["error"] == "ValueError: no fit" and not row["strokes_right"]
    good = {**row, "error": "", "shape_error": 0.0, "strokes_right": True}
    s = summarise_exact([row, good, good])[0]
    assert s["errors"] == 1 and s["worst"] == np.inf and s["strokes_right"] == pytest.approx(2 / 3)
    assert not s["goals_met"]


def test_people_cases_come_from_the_remaining_drawers_and_join_at_the_same_sample(data):
    cases = people_cases(data, "dev", fractions=[0.3, 0.7], alphabets=["Latin"], limit=4, k=3)
    assert cases
    for c in cases:
        assert c.drawer != c.reference and c.prompt.n_strokes <= c.demo.n_strokes
        assert np.allclose(c.joined_prompt[-1], c.prompt.strokes[-1][-1])
        d = data.drawings(alphabet=c.alphabet, character=c.character, drawer=c.drawer)[0]
        assert d.n_strokes == c.demo.n_strokes          # same_strokes
    renditions = {(c.character, c.reference) for c in cases}
    assert all(template_drawer(data, "Latin", ch).drawer == ref for ch, ref in renditions)


def test_people_rows_measure_replay_and_geogp_alike_and_record_failures(data):
    from p2a import ProcrustesReplay

    case = people_cases(data, "dev", fractions=[0.5], alphabets=["Latin"], limit=2, drawers=None)[0]
    tpl = data.drawings(alphabet=case.alphabet, character=case.character, drawer=case.reference)[0]
    models = {"geogp_k1": GeoGP(preset="people").fit(case.demo),
              "replay": ProcrustesReplay().fit(tpl.joined(20.0)), "geogp_k3": RuntimeError("boom")}
    rows = {r["method"]: r for r in people_rows(models, case)}
    assert rows["geogp_k3"]["error"] == "RuntimeError: boom" and np.isnan(rows["geogp_k3"]["shape_error"])
    assert rows["geogp_k1"]["error"] == rows["replay"]["error"] == ""
    assert all(np.isfinite(rows[m]["shape_error"]) for m in ("geogp_k1", "replay"))
    s = summarise_people(list(rows.values()))[0]
    assert s["errors_geogp_k3"] == 1 and s["median_geogp_k3"] == np.inf


def test_recognition_cases_and_a_failed_prompt_is_never_correct(data):
    (alphabet, templates, prompts), = recognition_cases(data, "dev", fractions=[1.0], alphabets=["Greek"],
                                                        limit=3, drawers=[2, 3])
    assert alphabet == "Greek" and templates and all(t.n_strokes >= 2 for t in templates.values())
    assert all(p["prompt"].lifted and p["drawer"] != templates[p["character"]].drawer for p in prompts)
    rows = [{"method": "m", "fraction": 1.0, "top1": True, "correct": True, "error": ""},
            {"method": "m", "fraction": 1.0, "error": "ValueError: no"}]
    s = summarise_recognition(rows)[0]
    assert s["errors"] == 1 and s["top1"] == 0.5 and s["correct"] == 0.5 and not s["goal"]
