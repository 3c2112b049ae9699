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
                           "max_targets=1", "starts=[0.0,0.3]", "~methods.segments_exhaustive",
                           f"hydra.run.dir={out}"],
                          cwd=ROOT, env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    res = json.loads((out / "mid_skill.json").read_text())
    prefix, seg = res["prefix_only"], res["segments"]
    assert prefix["prompts_per_start"] == seg["prompts_per_start"] > 5
    assert seg["mid_pooled"] < 0.5 * prefix["mid_pooled"]
    assert seg["median_by_start"]["0"] < 0.2 and "| segments |" in proc.stdout
    # a 26-skill library built with each method's settings names mid-skill prompts' skills
    # only when it aligns segments; the start prior ranks, the continuation is the same
    assert seg["top1_by_start"]["0.3"] > prefix["top1_by_start"]["0.3"]
    prior = res["segments_start_prior"]
    assert prior["median_by_start"] == seg["median_by_start"]
    assert set(prior["top1_by_start"]) == {"0", "0.3"} and "top-1 of a library" in proc.stdout
