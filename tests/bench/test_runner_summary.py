import math

import numpy as np
import pytest

from p2a.bench.cases import make_cases
from p2a.bench.method import Method
from p2a.bench.runner import run_completion, score
from p2a.bench.summary import aggregate, markdown, merge_rows, read_csv, stats, write_csv


def test_method_builds_fresh_models_and_drops_none_fields():
    m = Method("geogp", {"_target_": "p2a.GeoGP", "preset": "default", "alignment": None})
    assert m.model == {"_target_": "p2a.GeoGP", "preset": "default"}
    a, b = m.make(), m.make()
    assert a is not b and a.alignment.name == "procrustes"
    dmp = Method("dmp", {"_target_": "p2a.predictors.dmp.DMPPeer"}, label="DMP", oracle_goal=True)
    assert dmp.display == "DMP (oracle goal)"
    with pytest.raises(ValueError, match="_target_"):
        Method("x", {"window": 3})
    with pytest.raises(ValueError, match="horizon"):
        Method("x", {"_target_": "p2a.CartesianGP"}, horizon="forever")


def test_score_of_a_perfect_prediction_is_zero():
    truth = np.c_[np.linspace(0, 1, 20), np.zeros(20)]
    s = score(truth, truth)
    assert s["E"] == 0 and s["shape_error"] < 1e-12 and s["endpoint_error"] == 0
    with pytest.raises(ValueError):
        score(truth, np.zeros((0, 2)))


def test_run_completion_rows_and_errors_are_recorded():
    cases = make_cases(["Angle"], fractions=[0.3, 0.5], jitter=[0.0], max_targets=2)
    replay = Method("procrustes_replay", {"_target_": "p2a.ProcrustesReplay"})
    rows, kept = run_completion(replay, cases, progress=False, keep={cases[0].case_id})
    assert len(rows) == len(cases) and list(kept) == [cases[0].case_id]
    for r in rows:
        assert r["error"] == "" and r["steps"] > 0
        assert math.isfinite(r["shape_error"]) and r["shape_error"] >= 0
        assert r["E"] >= 0 and r["time_s"] > 0
    dmp_without_oracle = Method("dmp", {"_target_": "p2a.predictors.dmp.DMPPeer"})
    rows, _ = run_completion(dmp_without_oracle, cases[:2], progress=False)
    assert all("goal" in r["error"] and math.isnan(r["shape_error"]) for r in rows)


def test_csv_round_trip_merge_and_markdown(tmp_path):
    cases = make_cases(["Angle", "Line"], fractions=[0.3, 0.5], jitter=[0.0], max_targets=2)
    a, _ = run_completion(Method("procrustes_replay", {"_target_": "p2a.ProcrustesReplay"}),
                          cases, progress=False)
    b, _ = run_completion(Method("dmp", {"_target_": "p2a.predictors.dmp.DMPPeer"},
                                 oracle_goal=True, label="DMP"), cases, progress=False)
    write_csv(tmp_path / "a.csv", a)
    write_csv(tmp_path / "b.csv", b)
    back = read_csv(tmp_path / "a.csv")
    assert back[0]["shape_error"] == pytest.approx(a[0]["shape_error"])
    assert back[0]["k"] == a[0]["k"] and back[0]["oracle_goal"] is False
    rows = merge_rows([tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "a.csv"])
    assert len(rows) == 2 * len(cases)
    agg = aggregate(rows)
    assert agg["methods"] == ["procrustes_replay", "dmp"]
    assert agg["halves"] == ["dev", "test"]
    cell = agg["completion"]["dmp"]["test"]["by_fraction"]["0.3"]["shape_error"]
    assert cell["n"] == 2 and cell["median"] > 0
    text = markdown(agg)
    assert "DMP (oracle goal)" in text and "dev half" in text and "test half" in text


def test_stats_ignore_nan():
    s = stats([1.0, 2.0, float("nan"), 3.0])
    assert s["median"] == 2.0 and s["n"] == 3 and s["n_all"] == 4
    assert math.isnan(stats([])["median"])


def test_report_headline_is_single_shape_sets_and_mixed_sets_come_apart(tmp_path):
    from p2a.bench.summary import write_report

    cases = make_cases(["Angle", "Multi_Models_1"], fractions=[0.3], jitter=[0.0], max_targets=2)
    rows, _ = run_completion(Method("procrustes_replay", {"_target_": "p2a.ProcrustesReplay"}),
                             cases, progress=False)
    agg = write_report(tmp_path, rows)
    assert agg["completion"]["procrustes_replay"]["dev"]["shapes"] == ["Angle"]
    assert agg["mixed"]["completion"]["procrustes_replay"]["dev"]["shapes"] == ["Multi_Models_1"]
    text = (tmp_path / "summary.md").read_text()
    head, mixed = text.split("## Mixed sets, reported apart")
    assert "Multi_Models_1" not in head and "| procrustes_replay | dev |" in mixed


def test_classification_counts_commits_apart_from_top1():
    rows = [{"method": "geogp", "half": "dev", "fraction": 0.5, "correct": c, "ambiguous": a,
             "unknown": u, "library_size": 30, "error": ""}
            for c, a, u in ((True, False, False), (True, True, False), (False, False, False),
                            (False, True, False), (True, False, True), (False, False, True))]
    e = aggregate([], rows)["classification"]["geogp"]["dev"]["0.5"]
    assert e["top1"] == 0.5 and e["commit_rate"] == 2 / 6 and e["committed_correct"] == 1 / 6


def test_paired_comparison_counts_prompts_where_geogp_is_lower_and_tests_the_sign():
    """The prompt-by-prompt comparison the medians hide: wins, ties left out of the sign
    test, NaN rows skipped, one cell per (half, fraction), and its markdown section."""
    from p2a.bench.summary import paired

    rows = []
    for i, (g, r) in enumerate([(0.1, 0.2), (0.1, 0.2), (0.3, 0.2), (0.2, 0.2), (math.nan, 0.1)]):
        for method, e in (("geogp", g), ("procrustes_replay", r)):
            rows.append(dict(method=method, case_id=f"c{i}", half="test", fraction=0.3,
                             shape_error=e))
    cell = paired(rows)["test"]["0.3"]
    assert (cell["n"], cell["wins"], cell["ties"]) == (4, 2, 1)
    assert cell["lower"] == 0.5 and cell["p"] == pytest.approx(1.0)   # 2 of 3 decided: P(X >= 2) x 2
    assert paired([r for r in rows if r["method"] == "geogp"]) == {}
    text = markdown({**aggregate([]), "paired": paired(rows)})
    assert "| test | 0.3 | 4 | 50 % | 1 |" in text


def test_a_method_builds_only_predictors_and_an_oracle_one_only_with_the_oracle():
    with pytest.raises(ValueError, match="not a Predictor"):
        Method("bad", {"_target_": "p2a.geometry.similarity.Similarity"}).make()
    with pytest.raises(ValueError, match="oracle_goal: true"):
        Method("dmp", {"_target_": "p2a.predictors.dmp.DMPPeer"}).make()
    assert Method("dmp", {"_target_": "p2a.predictors.dmp.DMPPeer"}, oracle_goal=True).make()
    # a non-GeoGP method's skill-library study builds its predictor from the whole node
    replay = Method("r", {"_target_": "p2a.ProcrustesReplay", "points": 32}, classify=True)
    assert replay.library == {"_target_": "p2a.ProcrustesReplay", "points": 32}
    geogp = Method("g", {"_target_": "p2a.GeoGP", "preset": "paper"}, classify=True)
    assert geogp.library == {"preset": "paper"}
