"""The fault matrix, run short: every case ends in a true, honest outcome."""

import csv
from pathlib import Path

from hydra import compose, initialize_config_dir

ROOT = Path(__file__).resolve().parents[2]


def _cfg(*overrides):
    with initialize_config_dir(str(ROOT / "conf"), version_base=None):
        return compose("faults", overrides=list(overrides))


def test_quick_matrix_every_case_true_and_honest(tmp_path):
    from experiments.faults import run

    # the latency goal is wall time, so it is the machine's: judged by the apps and the perf
    # benchmark, not here (a slow CI runner would turn a true completion into "held")
    rows = run(_cfg("quick=true", "+goals.takeover_latency_ms=null"), tmp_path)
    by = {r["scenario"]: r for r in rows}
    assert set(by) == {"nominal", "dead_link", "off_board", "corrupt_checkpoint", "nan_stream"}
    for r in rows:
        assert r["true"] and r["honest"], r
    assert by["nominal"]["outcome"] == "completed"
    assert by["dead_link"]["outcome"] == "held" and "dead" in by["dead_link"]["reason"]
    assert by["off_board"]["stop_reason"] == "off_board"
    assert by["corrupt_checkpoint"]["outcome"] == "aborted"
    assert "corrupt" in by["corrupt_checkpoint"]["reason"]
    assert by["nan_stream"]["rejected"] > 0
    with open(tmp_path / "faults.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert [t["scenario"] for t in table] == [r["scenario"] for r in rows]
    assert {"outcome", "reason", "ink_mm", "coverage", "tracking_mm", "saturation"} <= set(table[0])
    md = (tmp_path / "faults.md").read_text()
    assert md.startswith("| scenario | outcome | reason |") and md.count("\n") == len(rows) + 2
    # the corrupt checkpoint was refused, and nothing half-written is left besides it
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "config.yaml", "corrupt_checkpoint.pt", "faults.csv", "faults.md"]


def test_link_mode_counts_false_alarms(tmp_path):
    from experiments.faults import run

    rows = run(_cfg("mode=link", "link.runs=20",
                    "link.levels=[{loss: 0.05, latency: 0.05, jitter: 0.1}]"), tmp_path)
    adaptive, fixed = rows
    assert adaptive["watchdog"] == "adaptive" and fixed["watchdog"] == "fixed"
    assert adaptive["false_alarm_runs"] == 0 and adaptive["false_takeovers"] == 0
    assert adaptive["timeout_median_ms"] > fixed["timeout_median_ms"] == 200.0
    assert (tmp_path / "link.md").read_text().startswith("| loss |")
