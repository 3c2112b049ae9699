"""The calibration, corpus and open-set apps run small, through their Hydra ``main``, in
this process (so that the inputs can be cut down), each checked on a number it must get
right for a reason outside the app."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
from hydra.core.global_hydra import GlobalHydra


def _main(module, monkeypatch, out, *overrides):
    """``python -m experiments.<module> hydra.run.dir=<out> <overrides>``, in process."""
    import importlib

    app = importlib.import_module(f"experiments.{module}")
    GlobalHydra.instance().clear()
    monkeypatch.setattr(sys, "argv", [module, f"hydra.run.dir={out}", *overrides])
    try:
        app.main()
    finally:
        GlobalHydra.instance().clear()
    return app


def test_calibrate_fits_a_tube_that_covers_its_own_cases_at_each_level(tmp_path, monkeypatch):
    """Split-conformal: the quantile at a level is chosen so that the mean of the two
    coverages on the fitted cases is that level, so on those cases (collected again here)
    the written calibration covers 50 / 80 / 95 % up to one sample in either reading."""
    import experiments.calibrate as calibrate
    from p2a.uncertainty import TubeCalibration, coverage, scores

    seen = []
    collect = calibrate.collect

    def keep(method, cases):
        records = collect(method, cases)
        seen.append(records)
        return records

    monkeypatch.setattr(calibrate, "collect", keep)
    out = tmp_path / "calibrate"
    _main("calibrate", monkeypatch, out, "only=[procrustes_replay]", "calibrate.fractions=[0.3]",
          "calibrate.jitter=[0.0]", "evaluate.fractions=[0.5]", "evaluate.jitter=[0.0]")
    cal = TubeCalibration.from_dict(json.loads((out / "procrustes_replay.json").read_text()))
    fitted = seen[0]                     # the dev half; seen[1] is the test half
    assert cal.info["cases"] == len(fitted) and len(seen) == 2
    A, B = [], []
    for r in fitted:
        a, b = scores(r["positions"], cal.sigma(r["inputs"]), r["truth"])
        A.append(a)
        B.append(b)
    A, B = np.concatenate(A), np.concatenate(B)
    assert cal.info["samples_a"] == len(A)
    for level in (0.5, 0.8, 0.95):
        got = np.mean(coverage(A, B, cal.quantile(level)))
        assert abs(got - level) <= 1.0 / min(len(A), len(B)) + 1e-9
    assert json.loads((out / "tube.json").read_text())["procrustes_replay"]["cases"] == len(seen[1])


def test_corpus_check_completes_every_exact_prefix(tmp_path, monkeypatch):
    """The prompt is an exact prefix of the very demonstration the skill was fitted on, so
    every case must come back within 2 % shape error: one shape of each kind but the long
    one, at f = 0.5, is eight cases and eight within 2 %."""
    import p2a.datasets.corpus

    full = p2a.datasets.corpus.corpus

    def one_of_each_kind(**kw):
        first = {}
        for s in full(**kw):
            first.setdefault(s.kind, s)
        return [s for k, s in first.items() if k != "long"]

    monkeypatch.setattr(p2a.datasets.corpus, "corpus", one_of_each_kind)
    out = tmp_path / "corpus"
    _main("corpus_check", monkeypatch, out, "half=dev", "fractions=[0.5]")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["all"]["cases"] == 8
    assert summary["all"]["within_2pct"] == 8


def test_open_set_main_on_a_cut_down_split(tmp_path, monkeypatch):
    """Eight LASA shapes split into halves of four (two known, two absent each). Each LASA
    set holds seven demonstrations of its shape and the reference is demo 0, so each half has
    4 × 6 prompts at one fraction; and the ceiling, the best rule of the same form chosen on
    the half itself, is never below the fitted rule on a half where that rule lets no more
    absent prompts commit than the ceiling allows."""
    from p2a.bench import cases
    from p2a.datasets import lasa

    eight = ["Angle", "BendedLine", "CShape", "GShape", "JShape", "Leaf_1", "Sine", "Worm"]
    halves = lasa.split_halves(eight)
    demos = cases.skill_library_demos

    monkeypatch.setattr(lasa, "split_halves", lambda names=None: {k: list(v) for k, v in halves.items()})
    monkeypatch.setattr(cases, "skill_library_demos",
                        lambda **kw: {n: d for n, d in demos(**kw).items() if n in eight})
    out = tmp_path / "open_set"
    _main("open_set", monkeypatch, out, "fractions=[0.5]")
    summary = json.loads((out / "summary.json").read_text())
    compared = 0
    for half in ("dev", "test"):
        s = summary[half]["0.5"]
        assert s["prompts"] == 4 * 6
        assert summary["probabilities"][half]["prompts"] == 4 * 6 * 2    # clean and jittered
        if s["absent_committed"] <= 0.02:
            assert s["known_correct"] <= s["known_correct_ceiling"]
            compared += 1
    assert compared > 0
    rule = json.loads((out / "open_set.json").read_text())
    assert len(rule["thresholds"]) == len(rule["edges"]) - 1
    assert (out / "classification_reliability.png").stat().st_size > 0


@pytest.fixture(autouse=True)
def _agg():
    import matplotlib

    matplotlib.use("Agg")
