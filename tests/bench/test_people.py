"""The people protocols' cases: re-timing, the pace cases and their rows, Omniglot's cases."""

import numpy as np
import pytest

from p2a import SkillLibrary
from p2a.bench.people import pace_cases, pace_rows, prediction_cases, recognition_cases, retimed
from p2a.datasets.demos import load_demo
from p2a.datasets.omniglot import load_omniglot
from p2a.geometry.paths import arc_length_resample


def test_retimed_keeps_the_path_and_changes_only_the_sample_count():
    demo = load_demo("alpha")
    for pace in (0.25, 0.5, 2.0, 4.0):
        fast = retimed(demo, pace)
        assert abs(len(fast) - (len(demo) - 1) / pace - 1) <= 1
        assert np.abs(arc_length_resample(fast, 200) - arc_length_resample(demo, 200)).max() < 2e-3
    varying = retimed(demo, 1.0, varying=True)
    steps = np.linalg.norm(np.diff(varying, axis=0), axis=1)
    assert steps[-20:].mean() > 2.5 * steps[:20].mean()     # slow start, fast end
    with pytest.raises(ValueError, match="pace"):
        retimed(demo, 0.0)


def test_the_people_preset_commits_at_every_pace_where_the_default_does_not():
    demos = {n: load_demo(n) for n in ("alpha", "s", "heart")}
    cases = pace_cases(demos, paces=(0.25, 4.0), fractions=(0.9,))
    assert len(cases) == 3 * 3            # two paces and the varying one, per demo
    committed = {}
    for preset in ("default", "people"):
        lib = SkillLibrary(model=preset)
        for name, demo in demos.items():
            lib.add(name, demo)
        rows = pace_rows(lib, cases)
        committed[preset] = np.mean([r["committed"] for r in rows])
        if preset == "people":
            errors = [r["shape_error"] for r in rows]
            assert np.median(errors) < 0.05 and max(errors) < 0.1   # of a short rest (10 %)
    assert committed["people"] == 1.0 and committed["default"] < 0.5


def test_omniglot_cases_are_other_drawers_single_strokes_moved_and_cut():
    data = load_omniglot()
    cases = prediction_cases(data, "dev", fractions=[0.5], drawers=[2, 3], alphabets=["Greek"])
    assert cases and all(c.drawer in (2, 3) and c.reference == 1 and c.alphabet == "Greek" for c in cases)
    for c in cases[:5]:
        d = data.drawings(alphabet="Greek", character=c.character, drawer=c.drawer)[0]
        whole = c.similarity.apply(d.strokes(20.0)[0])
        assert np.allclose(np.vstack([c.prompt, c.truth]), whole)
    (alphabet, skills, prompts), = recognition_cases(data, "dev", fractions=[0.5, 1.0], drawers=[2],
                                                     alphabets=["Latin"])
    # drawer 2 prompts every character whose skill it is not (a too-short drawing of drawer
    # 1 hands the skill to the next drawer)
    assert alphabet == "Latin" and len(skills) == 26 and 2 * 24 <= len(prompts) <= 2 * 26
    assert all(len(r) == 1 and len(r[0]) >= 15 for r in skills.values())
