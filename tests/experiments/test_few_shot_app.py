"""The few-shot study, run small: every method and K reported, the replay peer's K = 1 row
equal to the plain replay on the same cases, the scale section (commits among many skills)
with the rest and alone, and one-line refusals."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def _app(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "experiments.few_shot", *args], cwd=cwd,
                          env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True, text=True,
                          timeout=300)


def test_few_shot_app_reports_every_method_and_k(tmp_path):
    from p2a import ProcrustesReplay
    from p2a.bench.cases import make_cases
    from p2a.datasets.lasa import load_shape
    from p2a.metrics import shape_error

    out = tmp_path / "fs"
    proc = _app("half=dev", "max_shapes=1", "max_prompts=2", "ks=[1,3]",
                "~peers.ProMP", "scale.skills=8", f"hydra.run.dir={out}")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    everything = json.loads((out / "summary.json").read_text())
    table = [s for s in everything if "method" in s]
    recognition = [s for s in everything if s.get("recognition")]
    assert [(s["k"], s["fraction"]) for s in recognition] == [(k, f) for k in (1, 3)
                                                               for f in (0.3, 0.5, 0.7, 0.9)]
    # one set (Angle) is the library's only skill and no set is absent
    assert all(s["absent"] == 0 and s["known"] > 0 and s["wrong"] == 0 for s in recognition)
    assert [(s["method"], s["k"]) for s in table] == [("GeoGP", 1), ("GeoGP", 3),
                                                      ("MultiReferenceReplay", 1),
                                                      ("MultiReferenceReplay", 3)]
    rows = list(csv.DictReader(open(out / "rows.csv")))
    # K = 3 keeps only prompts from demos 3 on: none of a rendition's own
    assert all(int(r["case"].split("/")[2][1:]) >= 3 for r in rows if r["k"] == "3")
    # the replay peer with one rendition is ProcrustesReplay on the same cases
    mine = [r for r in rows if r["method"] == "MultiReferenceReplay" and r["k"] == "1"]
    cases = {c.case_id: c for c in make_cases(["Angle"], [0.3, 0.5], [0.0005])}
    from p2a.predictors.base import REPLAY_SETTINGS

    replay = ProcrustesReplay(**REPLAY_SETTINGS).fit(load_shape("Angle")[0])
    for r in mine:
        c = cases[r["case"]]
        assert np.isclose(float(r["shape_error"]), shape_error(c.truth, replay.predict(c.prompt).positions))
    assert (out / "few_shot.png").stat().st_size > 0 and "| GeoGP | 3 |" in proc.stdout
    # the scale section: Angle and 7 distractors, the first two prompts per K, rule on and off
    scale = [s for s in everything if s.get("scale")]
    assert [(s["open_set"], s["k"], s["fraction"]) for s in scale] == [
        (rule, k, f) for rule in ("default", "none") for k in (1, 3) for f in (0.3, 0.5)]
    assert all(s["skills"] == 8 and s["prompts"] == 1 for s in scale)
    assert "Commits among 8 skills" in proc.stdout and (out / "scale.md").exists()
    assert len(list(csv.DictReader(open(out / "scale_rows.csv")))) == 8
    # the repeats section: K = 3 repeats of the first dev repeat demo, its tube the repeats one
    repeats = [s for s in everything if s.get("repeats")]
    assert [(s["half"], s["k"], s["cases"]) for s in repeats] == [("dev", 1, 2), ("dev", 3, 2)]
    assert all(0.0 <= s["covered_0.95"] <= 1.0 and s["width_ratio"] > 0 for s in repeats)
    rep_rows = list(csv.DictReader(open(out / "repeat_rows.csv")))
    assert [r["calibration"] for r in rep_rows] == ["default_repeat"] * 2 + ["few_shot_repeat_3"] * 2
    assert {r["calibration"] for r in rows if r["method"] == "GeoGP"} == {"default", "few_shot_3"}
    assert "| repeats | K |" in proc.stdout


def test_few_shot_app_runs_the_scale_section_alone(tmp_path):
    out = tmp_path / "scale"
    proc = _app("half=test", "max_shapes=2", "ks=[3]", "scale.only=true", "scale.skills=10",
                "scale.fractions=[0.9]", "+model.train=false", f"hydra.run.dir={out}")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert not (out / "rows.csv").exists()          # no few-shot rows, peers or recognition
    table = json.loads((out / "summary.json").read_text())
    assert all(s["scale"] for s in table) and [s["k"] for s in table] == [1, 3, 1, 3]
    rows = list(csv.DictReader(open(out / "scale.csv")))
    assert [int(r["prompts"]) for r in rows] == [12, 8, 12, 8]   # 2 shapes × demos K .. 6
    assert all(int(r["correct"]) + int(r["wrong"]) + int(r["no_commit"]) == int(r["prompts"])
               for r in rows)
    assert (out / "scale.md").read_text().startswith("Commits among 10 skills (2 shapes")


def test_few_shot_app_refuses_bad_settings_in_one_line(tmp_path):
    for bad in ("ks=[0,2]", "half=train", "+library.second_rendition=maybe", "+library.bogus=1",
                "+library.model=1", "+library.rendition_ambiguity_margin=-0.001"):
        proc = _app(bad, f"hydra.run.dir={tmp_path / 'bad'}")
        assert proc.returncode != 0
        assert proc.stderr.strip().splitlines()[-1].startswith("error: "), proc.stderr[-500:]
        assert not (tmp_path / "bad" / "summary.json").exists()


def test_the_library_settings_reach_the_recognition_and_scale_libraries():
    from omegaconf import OmegaConf

    from experiments.few_shot import FewShotApp, _library

    cfg = OmegaConf.merge(OmegaConf.structured(FewShotApp),
                          {"library": {"second_rendition": True, "rendition_margin": 3.0,
                                       "rendition_ambiguity_margin": 0.001}})
    lib = _library(cfg, {"_target_": "p2a.GeoGP", "train": False})
    assert lib.second_rendition is True and lib.rendition_margin == 3.0
    assert lib.rendition_ambiguity_margin == 0.001
    assert lib.open_set is not None                   # the default rule, unless overridden
    plain = _library(OmegaConf.structured(FewShotApp), {"_target_": "p2a.GeoGP"})
    assert plain.second_rendition is False and plain.rendition_margin == 2.0
    assert plain.rendition_ambiguity_margin is None
