"""experiments.people, run small: every table it prints comes from rows it wrote, and a bad
setting ends it in one line."""

import csv
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _run(tmp_path, *overrides):
    return subprocess.run([sys.executable, "-m", "experiments.people", *overrides,
                           f"hydra.run.dir={tmp_path / 'run'}"], cwd=ROOT,
                          env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True, text=True,
                          timeout=600)


def test_people_app_writes_prediction_and_recognition_rows(tmp_path):
    proc = _run(tmp_path, "half=dev", "sections=[prediction,recognition]", "drawers=[2]",
                "ks=[1]", "max_cases=4", "presets=[people]", "fractions=[0.5]",
                "recognition_fractions=[1.0]", "absent=false")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    pred = list(csv.DictReader((tmp_path / "run" / "prediction_rows.csv").open()))
    assert {r["method"] for r in pred} == {"geogp_people", "replay"} and len(pred) == 8
    assert all(float(r["shape_error"]) >= 0 for r in pred)
    assert (tmp_path / "run" / "people_examples.png").stat().st_size > 10_000
    rec = list(csv.DictReader((tmp_path / "run" / "recognition_rows.csv").open()))
    # the three dev alphabets' 97 characters, one prompt each from drawer 2 (but where drawer
    # 2's drawing is the skill), for GeoGP, $1 and $P alike
    methods = [r["method"] for r in rec]
    assert set(methods) == {"geogp_people", "$1", "$P"}
    n = methods.count("$P")
    assert 90 <= n <= 97 and methods.count("$1") == methods.count("geogp_people") == n
    assert {r["alphabet"] for r in rec} == {"Greek", "Japanese_(katakana)", "Latin"}
    assert f"| geogp_people | 1.000 | False | {n} |" in proc.stdout
    assert f"| $P | 1.000 | False | {n} |" in proc.stdout


def test_people_app_refuses_a_bad_setting_in_one_line(tmp_path):
    for bad in ("half=train", "sections=[nope]", "presets=[nope]", "fractions=[1.5]",
                "sections=[calibrate]"):     # the test half: calibrate fits on dev only
        proc = _run(tmp_path, bad)
        assert proc.returncode != 0, bad
        assert proc.stderr.strip().splitlines()[-1].startswith("error: "), proc.stderr[-500:]
        assert not (tmp_path / "run" / "prediction_rows.csv").exists()
