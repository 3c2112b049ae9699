"""experiments.core_checks runs and its headline numbers hold."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_core_checks_writes_sane_numbers(tmp_path):
    out = tmp_path / "cc"
    proc = subprocess.run([sys.executable, "-m", "experiments.core_checks",
                           f"hydra.run.dir={out}", "fractions=[0.5]"], cwd=ROOT,
                          env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    res = json.loads((out / "core_checks.json").read_text())
    sc = res["self_consistency"]
    assert sc["cases"] == 6 and sc["median_shape_error"] < 0.01
    assert len(res["paper_claim"]) == 9 and min(r["ratio"] for r in res["paper_claim"]) >= 5
