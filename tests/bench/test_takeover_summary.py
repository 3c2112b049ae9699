"""experiments.summarise over a takeover sweep: a table of the jobs' outcomes and key
measurements, the jobs that left no metrics.json named with their rerun, and a one-line error
for inputs with nothing to summarise."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from experiments.summarise import IncompleteSweep, run

ROOT = Path(__file__).resolve().parents[2]
TASK = ["scenario=passive,active", "scenario.truncate=5"]
METRICS = {
    "passive": dict(scenario="passive", outcome="held", reason="executed 5 predicted samples",
                    goals_missed=["coverage 0.09 < 0.95"], ink_error_mm=0.12, ink_coverage=0.09,
                    tracking_rms_mm=0.2, takeover_latency_ms=8.0),
    "active": dict(scenario="active", outcome="completed", reason="executed the whole continuation",
                   goals_missed=[], ink_error_mm=0.51, ink_coverage=1.0, tracking_rms_mm=0.22,
                   takeover_latency_ms=28.0, skill="s",
                   probabilities_at_commit={"alpha": 0.02, "s": 0.98}),
}


def _sweep(root, missing=()):
    (root).mkdir(parents=True)
    (root / "multirun.yaml").write_text(yaml.safe_dump(
        {"hydra": {"job": {"name": "takeover"}, "overrides": {"task": TASK, "hydra": []}}}))
    for num, name in enumerate(("passive", "active")):
        d = root / str(num)
        (d / ".hydra").mkdir(parents=True)
        (d / ".hydra" / "overrides.yaml").write_text(
            yaml.safe_dump([f"scenario={name}", "scenario.truncate=5"]))
        if num not in missing:
            (d / "metrics.json").write_text(json.dumps(METRICS[name]))
    return root


def test_a_takeover_sweep_is_summarised_into_a_table(tmp_path):
    sweep = _sweep(tmp_path / "sweep")
    res = run([sweep], tmp_path / "out", title="LASA benchmark (cross-demo protocol)")
    assert res["rows"] == 2 and res["status"]["complete"]
    md = (tmp_path / "out" / "summary.md").read_text()
    assert md.startswith("# Takeover sweep\n") and "2 of 2" in md
    assert ("| scenario=passive scenario.truncate=5 | passive | held | 0.12 | 0.09 | 0.20 | 8 | – "
            "| coverage 0.09 < 0.95 |") in md
    assert "| active | completed | 0.51 | 1.00 | 0.22 | 28 | s (0.98) | – |" in md
    rows = (tmp_path / "out" / "takeover.csv").read_text().splitlines()
    assert rows[0].startswith("job,scenario,outcome,error_mm,coverage,tracking_rms_mm,"
                              "takeover_latency_ms,skill,probability_at_commit")
    assert len(rows) == 3
    snippet = (tmp_path / "out" / "readme_snippet.md").read_text()
    assert "python -m experiments.takeover -m scenario=passive,active scenario.truncate=5" in snippet


def test_a_takeover_job_without_metrics_is_named_with_its_rerun(tmp_path):
    sweep = _sweep(tmp_path / "sweep", missing=(1,))
    with pytest.raises(IncompleteSweep, match="python -m experiments.takeover -m scenario=active"):
        run([sweep], tmp_path / "out", require_complete=True)
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "INCOMPLETE" in md and "1 of 2" in md and "| passive | held |" in md


def _summarise(tmp_path, inputs):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "experiments.summarise", f"inputs=[{inputs}]",
                           f"hydra.run.dir={tmp_path / 'out'}"], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)


def test_the_app_summarises_a_takeover_sweep(tmp_path):
    out = _summarise(tmp_path, _sweep(tmp_path / "sweep"))
    assert out.returncode == 0, out.stderr[-2000:]
    assert (tmp_path / "out" / "summary.md").read_text().startswith("# Takeover sweep")


def test_a_folder_with_nothing_to_summarise_is_one_error_line(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "metrics.json").write_text('{"not": "a takeover"}')
    out = _summarise(tmp_path, tmp_path / "empty")
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: nothing to summarise under ")
    assert "no cases.csv" in lines[0] and "metrics.json" in lines[0]
