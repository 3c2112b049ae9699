"""The takeover app: fails fast with one line, writes an honest outcome, clean console."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHORT = ["scenario.demo=s", "scenario.draw_demo=false", "scenario.cut_fraction=0.35",
         "scenario.truncate=5"]


def _app(tmp_path, *args, timeout=300):
    env = dict(os.environ, MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "experiments.takeover", f"hydra.run.dir={tmp_path}", *args]
    return subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)


def test_app_writes_metrics_picture_and_config(tmp_path):
    out = _app(tmp_path, *SHORT)
    assert out.returncode == 0, out.stderr[-2000:]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["outcome"] == "held" and m["stop_reason"] == "truncated"
    assert {"reason", "goals_missed", "ink_coverage", "false_alarms", "takeover_true"} <= set(m)
    assert (tmp_path / "takeover.png").stat().st_size > 10_000
    assert (tmp_path / "config.yaml").exists()
    lines = out.stdout.splitlines()
    assert lines[0].startswith("passive: held — executed ") and "(truncate=5)" in lines[0]
    missed = lines[0].split(" | ")[1]          # the latency, too, on a slow machine
    assert missed.startswith("missed: ") and re.search(r"coverage 0\.\d+ < 0\.95", missed)
    assert "converged" not in out.stdout and "completed" not in out.stdout
    # nothing else on the console: no pybullet build banner, no argv[0]= lines
    assert len(lines) == 2 and lines[1].startswith("outputs:")
    assert out.stderr.strip() == ""


def test_app_runs_the_spatial_scenario(tmp_path):
    out = _app(tmp_path, "scenario=spatial", "scenario.truncate=8")
    assert out.returncode == 0, out.stderr[-2000:]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["scenario"] == "spatial" and m["outcome"] == "held" and m["stop_reason"] == "truncated"
    assert {"path_error_mm", "path_coverage", "tracking_rms_mm", "takeover_latency_ms",
            "real_time_factor"} <= set(m)
    assert (tmp_path / "takeover.png").stat().st_size > 10_000
    line = out.stdout.splitlines()[0]
    assert line.startswith("spatial: held — ") and " | path " in line and "ink" not in line


@pytest.mark.parametrize("override, message", [
    ("scenario.channel.loss=-0.1", "scenario.channel.loss=-0.1 must be in [0, 1)"),
    ("scenario.demo=no_such_demo", "scenario.demo=no_such_demo is not a bundled demo"),
    ("scenario.watchdog.timeout=0", "scenario.watchdog.timeout=0.0 must be > 0"),   # typed: a float
    ("sim.safety.saturation_ms=-5", "sim.safety.saturation_ms=-5 must be > 0"),
    ("goals.ink_coverage=1.5", "goals.ink_coverage=1.5 must be in [0, 1]"),
    ("scenario.intended.at=[0.5,0.0]", "scenario.intended.at=[0.5,0.0] puts the intended"),
    ("scenario.infeasible=drag", "scenario.infeasible=drag must be one of prefix, refuse"),
    ("learn=maybe", "learn=maybe must be true or false"),
    ("learn_checkpoint=''", "learn_checkpoint= must be a non-empty string"),
])
def test_app_reports_bad_input_in_one_line_before_simulating(tmp_path, override, message):
    out = _app(tmp_path, override)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    errors = [ln for ln in out.stderr.splitlines() if ln.startswith("error:")]
    assert len(errors) == 1 and message in errors[0], out.stderr
    assert not (tmp_path / "metrics.json").exists()        # nothing was simulated


def test_app_exit_status_is_nonzero_for_an_aborted_run(tmp_path):
    bad = tmp_path / "skill.pt"
    bad.write_bytes(b"PK\x03\x04 cut short")
    out = _app(tmp_path / "run", *SHORT, f"scenario.checkpoint={bad}")
    assert out.returncode == 1, out.stderr[-2000:]
    m = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert m["outcome"] == "aborted" and "corrupt" in m["reason"]
    assert out.stdout.startswith("passive: aborted — could not load the skill")


FINISHED = ["scenario.demo=s", "scenario.draw_demo=false", "scenario.cut_fraction=null",
            "scenario.operator.speed=2.0"]   # the link is never cut: the operator draws it all


def test_learn_adds_the_trace_of_a_run_the_operator_finished(tmp_path):
    from p2a import GeoGP

    out = _app(tmp_path / "one", *FINISHED, "learn=true")
    assert out.returncode == 0, out.stderr[-2000:]
    m = json.loads((tmp_path / "one" / "metrics.json").read_text())
    assert m["stop_reason"] == "operator finished"
    assert m["learned_rendition"] is True and m["renditions"] == 2 and m["learned_skill"] == "demo"
    assert m["learn_checkpoint"] == str(tmp_path / "one" / "learned.pt")
    assert " | learned rendition 2 of demo" in out.stdout.splitlines()[0]
    assert len(GeoGP.load(m["learn_checkpoint"]).renditions) == 2
    # the next run starts from the learned skill and learns on
    again = tmp_path / "again.pt"
    out = _app(tmp_path / "two", *FINISHED, "learn=true", f"learn_checkpoint={again}",
               f"scenario.checkpoint={m['learn_checkpoint']}")
    assert out.returncode == 0, out.stderr[-2000:]
    assert json.loads((tmp_path / "two" / "metrics.json").read_text())["renditions"] == 3
    assert len(GeoGP.load(again).renditions) == 3
    # a takeover of the learned skill starts the arm on its prediction's head, as one of a
    # single rendition does: the renditions' combination is causal
    out = _app(tmp_path / "three", *SHORT, f"scenario.checkpoint={again}")
    assert out.returncode == 0, out.stderr[-2000:]
    m = json.loads((tmp_path / "three" / "metrics.json").read_text())
    assert m["tube_calibration"] == "few_shot_repeat_3" and m["head_samples"] > 0


def test_learn_takes_nothing_from_a_run_the_robot_completed(tmp_path):
    out = _app(tmp_path, *SHORT, "learn=true")
    assert out.returncode == 0, out.stderr[-2000:]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["executed_samples"] > 0
    assert m["learned_rendition"] is False and m["learn_checkpoint"] is None
    assert not (tmp_path / "learned.pt").exists()
    assert out.stdout.splitlines()[0].endswith(" | nothing learned: the robot drew part of it")


def test_the_job_log_holds_the_scenario_the_phases_and_the_outcome(tmp_path):
    out = _app(tmp_path, *SHORT)
    assert out.returncode == 0, out.stderr[-2000:]
    log = (tmp_path / "takeover.log").read_text()
    outcome = out.stdout.splitlines()[0]
    assert f"outcome: {outcome}" in log               # the console's line, word for word
    assert "scenario passive, resolved:" in log and "cut_fraction: 0.35" in log
    for phase in ("model ready:", "watchdog fired:", "takeover fired:", "prediction:",
                  "executed ", f"outputs: {tmp_path}"):
        assert phase in log, phase
    assert len(out.stdout.splitlines()) == 2          # and the console keeps its two lines


def test_console_and_metrics_report_the_one_probability_the_arm_acted_on(tmp_path):
    out = _app(tmp_path, "scenario=active", "scenario.truncate=12")
    assert out.returncode == 0, out.stderr[-2000:]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert "probabilities" not in m
    shown = json.dumps({k: round(v, 3) for k, v in m["probabilities_at_commit"].items()})
    assert f" | skill {m['skill']}, probabilities_at_commit {shown}" in out.stdout.splitlines()[0]
    assert f"probabilities_at_commit {shown}" in (tmp_path / "takeover.log").read_text()


def test_help_lists_the_scenarios_and_settings_not_the_models_it_refuses():
    env = dict(os.environ, MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-m", "experiments.takeover", "--help"], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    text = out.stdout
    for name in ("passive", "active", "spatial"):
        assert f"\n  {name} " in text, name
    assert "cut_fraction:" in text and "ink_coverage:" in text and "learn_checkpoint:" in text
    for refused in ("dmp", "cartesian_gp", "procrustes_replay", "_schema", "kernel:"):
        assert refused not in text, refused
