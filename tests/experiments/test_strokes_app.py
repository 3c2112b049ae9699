"""experiments.strokes, run small: every section writes its rows, its summary and its table, and
a bad setting ends it in one line."""

import csv
import os
import subprocess
import sys
from pathlib import Path

from omegaconf import OmegaConf

ROOT = Path(__file__).resolve().parents[2]


def _cli(tmp_path, *overrides):
    return subprocess.run([sys.executable, "-m", "experiments.strokes", *overrides,
                           f"hydra.run.dir={tmp_path / 'run'}"], cwd=ROOT,
                          env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True, text=True,
                          timeout=300)


def _rows(path: Path) -> list[dict]:
    return list(csv.DictReader(path.open()))


def test_run_writes_every_section_from_a_tiny_subset(tmp_path):
    from experiments.strokes import StrokesApp, run

    cfg = OmegaConf.structured(StrokesApp(half="dev", limit=1, drawers=[2, 3, 4, 5], words=False,
                                          fractions=[0.5], recognition_fractions=[1.0], progress=False))
    results = run(cfg, tmp_path)
    assert set(results) == {"exact", "people", "recognition"}
    exact = _rows(tmp_path / "exact_rows.csv")
    assert exact and {r["alphabet"] for r in exact} <= {"Greek", "Japanese_(katakana)", "Latin"}
    assert any(r["cut"].startswith("lift") for r in exact) and all(r["error"] == "" for r in exact)
    people = _rows(tmp_path / "people_rows.csv")
    assert {"geogp_k1", "replay"} <= {r["method"] for r in people}
    rec = _rows(tmp_path / "recognition_rows.csv")
    assert {r["method"] for r in rec} == {"geogp_people_strokes", "geogp_people_joined", "$P"}
    # one character per alphabet: a library of one skill is always right at top-1
    assert all(r["top1"] == "True" for r in rec if not r["error"])
    summary = (tmp_path / "summary.md").read_text()
    assert "| all |" in summary and "| geogp_people_strokes | 1 |" in summary
    assert results["exact"][0]["group"] == "all" and results["exact"][0]["cases"] == len(exact)


def test_the_app_runs_from_the_command_line_and_refuses_a_bad_setting_in_one_line(tmp_path):
    proc = _cli(tmp_path, "half=dev", "sections=[exact]", "limit=1", "words=false", "fractions=[0.3]",
                "progress=false")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "| all |" in proc.stdout and (tmp_path / "run" / "exact_summary.csv").exists()
    for bad in ("half=train", "sections=[nope]", "fractions=[1.5]", "k=1", "preset=nope", "limit=0"):
        proc = _cli(tmp_path, bad)
        assert proc.returncode != 0, bad
        assert proc.stderr.strip().splitlines()[-1].startswith("error: "), proc.stderr[-500:]
