"""The mid-skill study, run small: segment alignment continues prompts that start part-way."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_segment_alignment_rescues_mid_skill_prompts(tmp_path):
    out = tmp_path / "mid"
    proc = subprocess.run([sys.executable, "-m", "experiments.mid_skill", "half=dev",
                           "max_targets=1", "starts=[0.0,0.3]", f"hydra.run.dir={out}"],
                          cwd=ROOT, env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    res = json.loads((out / "mid_skill.json").read_text())
    prefix, seg = res["prefix_only"], res["segments"]
    assert prefix["prompts_per_start"] == seg["prompts_per_start"] > 5
    assert seg["mid_pooled"] < 0.5 * prefix["mid_pooled"]
    assert seg["median_by_start"]["0"] < 0.2 and "| segments |" in proc.stdout
