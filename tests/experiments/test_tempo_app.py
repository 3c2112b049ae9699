"""The tempo study, run small: the default continues and names prompts drawn at other paces."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_tempo_app_reports_every_method_and_pace(tmp_path):
    out = tmp_path / "tempo"
    proc = subprocess.run([sys.executable, "-m", "experiments.tempo", "half=dev", "max_targets=1",
                           "rates=[0.5,1.0,2.0]", f"hydra.run.dir={out}"],
                          cwd=ROOT, env=dict(os.environ, MPLBACKEND="Agg"), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    res = json.loads((out / "tempo.json").read_text())
    assert set(res) == {"default", "tempo_1.5", "replay"}
    default, narrow = res["default"], res["tempo_1.5"]
    assert default["prompts_per_rate"] == 13 and set(default["median"]) == {"0.5", "1", "2"}
    # the narrow tempo prior errs far more on prompts drawn at half or twice the pace; GeoGP() not
    assert narrow["median"]["0.5"] > 5 * default["median"]["0.5"] and narrow["failed"]["2"] > 0.4
    assert max(default["failed"].values()) < 0.25
    assert default["top1"]["2"] > narrow["top1"]["2"] and "top1" not in res["replay"]
    assert "| default |" in proc.stdout and "top-1 of a library" in proc.stdout


def test_tempo_app_refuses_a_bad_pace_in_one_line(tmp_path):
    for bad in ("rates=[0.5,0]", "half=train"):
        proc = subprocess.run([sys.executable, "-m", "experiments.tempo", bad,
                               f"hydra.run.dir={tmp_path / 'bad'}"],
                              cwd=ROOT, env=dict(os.environ, MPLBACKEND="Agg"),
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode != 0
        assert proc.stderr.strip().splitlines()[-1].startswith("error: "), proc.stderr[-500:]
        assert not (tmp_path / "bad" / "tempo.json").exists()
