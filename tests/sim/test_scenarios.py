"""Short, headless versions of both takeover scenarios and of the Hydra app."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("p2a.geogp")

from p2a.sim.render import board_png  # noqa: E402
from p2a.sim.scenarios import run_active, run_passive  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
KEYS = {"ink_error_mm", "tracking_rms_mm", "takeover_latency_ms", "real_time_factor",
        "max_torque_ratio", "stop_reason"}
SHORT = dict(demo="s", draw_demo=False, cut_fraction=0.35, truncate=12)


def test_short_passive_takeover(tmp_path):
    r = run_passive(SHORT)
    m = r.metrics
    assert KEYS <= set(m)
    assert m["stop_reason"] == "truncated"
    assert m["ink_error_mm"] < 5.0
    assert m["tracking_rms_mm"] < 2.0
    assert 0 < m["takeover_latency_ms"] < 2000
    assert m["watchdog_delay_ms"] <= 1e3 * 0.2 + 60 + 1   # timeout + latency + jitter + 1 step
    assert m["max_torque_ratio"] < 1.0 and m["saturated_steps"] == 0
    assert m["max_command_step_mm"] < 0.5                   # no jump at the takeover
    assert len(r.ink.points("auto")) > 10
    png = board_png(tmp_path / "b.png", r)
    assert png.stat().st_size > 10_000


def test_channel_lost_before_a_skill_is_recognisable_holds():
    r = run_passive(dict(SHORT, cut_fraction=0.03))
    m = r.metrics
    assert m["stop_reason"].startswith("hold")
    assert "no skill recognisable" in r.message and "\n" not in r.message
    assert m["takeover_latency_ms"] is None
    auto = r.ink.points("auto")          # the arm holds: at most a blot where it stopped
    assert len(auto) == 0 or np.ptp(auto, axis=0).max() < 2e-3


def test_too_uncertain_prediction_holds():
    r = run_passive(dict(SHORT, max_std=1e-12, truncate=None))
    assert r.metrics["stop_reason"] == "uncertain"
    auto = r.ink.points("auto")
    if len(auto):   # holding: the pen stays where it was
        assert np.ptp(auto, axis=0).max() < 2e-3


def test_targets_outside_the_board_are_clipped_and_reported():
    r = run_passive(dict(SHORT, intended=dict(scale=1.0, angle_deg=0.0, at=[0.27, 0.0]),
                         truncate=None, cut_fraction=0.3))
    m = r.metrics
    assert m["clipped_targets"] > 0
    half = r.board.half
    pts = r.ink.points()
    assert np.all(np.abs(pts) <= half + 1e-3)


def test_short_active_takeover():
    r = run_active(dict(truncate=12, release_fraction=0.45))
    m = r.metrics
    assert KEYS <= set(m) and {"skill", "probabilities"} <= set(m)
    assert m["skill"] == "s"
    assert abs(sum(m["probabilities"].values()) - 1.0) < 1e-6
    assert 0 <= m["release_detection_ms"] < 100
    assert m["ink_error_mm"] < 5.0 and m["tracking_rms_mm"] < 2.0


def test_app_writes_metrics_picture_and_config(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "experiments.takeover", f"hydra.run.dir={tmp_path}",
           "scenario.demo=s", "scenario.draw_demo=false", "scenario.cut_fraction=0.35",
           "scenario.truncate=5"]
    out = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert KEYS <= set(m)
    assert (tmp_path / "takeover.png").stat().st_size > 10_000
    assert (tmp_path / "config.yaml").exists()
    assert "passive: ink_error" in out.stdout


def test_app_reports_bad_input_in_one_line(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "experiments.takeover", f"hydra.run.dir={tmp_path}",
           "scenario.demo=no_such_demo"]
    out = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    errors = [ln for ln in out.stderr.splitlines() if ln.startswith("error:")]
    assert len(errors) == 1


def test_release_before_a_skill_is_recognisable_holds():
    r = run_active(dict(release_fraction=0.04))
    assert r.metrics["stop_reason"].startswith("hold")
    assert "no skill recognisable" in r.message
