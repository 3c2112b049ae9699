"""Short, headless versions of both takeover scenarios: each ends in a true outcome.

The computing time that a takeover charges to the simulation is read from a fake clock
that advances :data:`TICK` a reading, so the runs do not depend on this machine's speed and
the latency is exact."""

import numpy as np
import pytest

from p2a.sim.physics.render import board_png
from p2a.sim.scenarios.registry import run_active, run_passive
from p2a.sim.takeover import continuation

KEYS = {"outcome", "reason", "goals_missed", "ink_coverage", "ink_error_mm", "tracking_rms_mm",
        "takeover_latency_ms", "real_time_factor", "max_torque_ratio", "stop_reason"}
SHORT = dict(demo="s", draw_demo=False, cut_fraction=0.35, truncate=12)


TICK = 0.05     # s per clock reading


class Clock:
    def __init__(self):
        self.now = 0.0

    def perf_counter(self):
        self.now += TICK
        return self.now


@pytest.fixture(autouse=True)
def clock(monkeypatch):
    c = Clock()
    monkeypatch.setattr(continuation, "time", c)
    return c


def _held_still(r, tol=2e-3):
    auto = r.ink.points("auto")
    return len(auto) == 0 or np.ptp(auto, axis=0).max() < tol


def test_short_passive_takeover(tmp_path):
    r = run_passive(SHORT)
    m = r.metrics
    assert KEYS <= set(m)
    # a truncated continuation is not a completed skill
    assert m["outcome"] == "held" and m["stop_reason"] == "truncated"
    assert "truncate=12" in m["reason"] and "\n" not in m["reason"]
    assert "coverage" in " ".join(m["goals_missed"]) and 0 < m["ink_coverage"] < 0.95
    assert m["ink_error_mm"] < 5.0
    assert m["tracking_rms_mm"] < 2.0
    # the head of the plan took one tick, the whole plan two more, less than drawing the
    # head takes: the arm starts on the head, one tick after the firing
    assert m["head_samples"] > 0
    assert [m["head_ms"], m["predict_ms"], m["plan_ms"]] == pytest.approx([1e3 * TICK] * 3, abs=1e-9)
    assert m["takeover_latency_ms"] == 1e3 * TICK
    assert m["takeover_true"] is True and m["false_alarms"] == 0
    # the firing came one learnt timeout after the last packet: timeout + latency + jitter + 1 step
    assert 0 < m["watchdog_delay_ms"] <= m["watchdog_timeout_ms"] + 60 + 1
    assert m["watchdog_timeout_ms"] >= 200                   # the configured floor
    assert m["max_torque_ratio"] < 1.0 and m["saturated_steps"] == 0
    assert m["max_command_step_mm"] < 0.5                   # no jump at the takeover
    assert 0 < m["model_evaluations_per_step"] < 0.5        # M and J not evaluated every step
    assert m["reach"]["kind"] == "ok" and m["reach"]["checked"] >= 2
    assert len(r.ink.points("auto")) > 10
    png = board_png(tmp_path / "b.png", r)
    assert png.stat().st_size > 10_000


def test_channel_lost_before_a_skill_is_recognisable_holds():
    r = run_passive(dict(SHORT, cut_fraction=0.03))
    m = r.metrics
    assert m["outcome"] == "held" and m["stop_reason"].startswith("hold")
    assert "no skill recognisable" in m["reason"] and "\n" not in m["reason"]
    assert m["takeover_latency_ms"] is None
    assert _held_still(r)           # the arm holds: at most a blot where it stopped


def test_dead_link_is_detected_not_a_normal_finish():
    r = run_passive(dict(SHORT, cut_fraction=0.0))
    m = r.metrics
    assert m["outcome"] == "held" and m["stop_reason"] == "hold: link dead"
    assert "dead from the start" in m["reason"]
    assert m["packets_dropped"] == m["packets_sent"] > 0
    assert 1000 <= m["watchdog_delay_ms"] <= 1002       # the connect timeout
    assert m["ink_coverage"] < 0.05 and len(r.ink.points("auto")) == 0
    prompt_ink = r.ink.points("prompt")           # the arm never moved: one blot at the start
    assert len(prompt_ink) == 0 or np.ptp(prompt_ink, axis=0).max() < 1e-3


def test_gated_run_holds_where_the_tube_is_too_wide():
    r = run_passive(dict(SHORT, truncate=None, gate=dict(slow_fraction=1e-9, max_fraction=1e-9)))
    m = r.metrics
    assert m["outcome"] == "held" and m["stop_reason"] == "gated"
    assert "tube" in m["reason"] and m["gate_reason"] in m["reason"]
    assert m["gated_steps"] == m["gate_cut"] == m["prediction_samples"] > 0
    assert _held_still(r)                 # it never draws past where it stops trusting itself


def test_gate_cuts_the_path_where_the_tube_crosses_the_limit():
    # the limit between the first and the largest half-width: some is drawn, then it holds
    probe = run_passive(dict(SHORT, truncate=None, gate=dict(slow_fraction=1e3, max_fraction=1e3)))
    lo, hi = probe.metrics["tube_fraction_first"], probe.metrics["tube_fraction_max"]
    limit = lo + 0.3 * (hi - lo)
    r = run_passive(dict(SHORT, truncate=None, gate=dict(slow_fraction=limit / 2,
                                                         max_fraction=limit)))
    m = r.metrics
    assert m["stop_reason"] == "gated" and m["outcome"] == "held"
    assert 0 < m["executed_samples"] < probe.metrics["executed_samples"]
    assert m["gate_slowed"] > 0 and m["gated_steps"] == m["gate_slowed"] + m["gate_cut"]
    assert m["tracking_rms_mm"] < 2.0 and np.all(np.abs(r.ink.points()) <= r.board.half + 1e-3)


def test_ungated_run_is_not_slowed_or_cut():
    r = run_passive(dict(SHORT, gate=dict(slow_fraction=1e3, max_fraction=1e3)))
    m = r.metrics
    assert m["gated_steps"] == 0 and m["gate_reason"] == "" and m["stop_reason"] == "truncated"


def test_continuation_off_the_board_is_cut_before_the_edge_not_clipped():
    r = run_passive(dict(SHORT, truncate=None, intended=dict(scale=1.5, angle_deg=90.0,
                                                              at=[0.25, 0.0])))
    m = r.metrics
    assert m["outcome"] == "held" and m["stop_reason"] == "off_board"
    assert "leaves the board" in m["reason"] and "feasible prefix" in m["reason"]
    assert m["reach"]["feasible"] < m["reach"]["total"]
    # every commanded knot lies in the drawable area and the arm never ran along the margin
    half = r.board.half
    assert np.all(np.abs(r.prediction) <= half + 1e-9)
    auto = r.ink.points("auto")
    along_margin = np.any(np.abs(auto) > half - 1e-3, axis=1)
    assert along_margin.sum() < 0.05 * len(auto)


def test_refuse_policy_executes_nothing_of_an_infeasible_path():
    r = run_passive(dict(SHORT, truncate=None, infeasible="refuse",
                         intended=dict(scale=1.5, angle_deg=90.0, at=[0.25, 0.0])))
    assert r.metrics["outcome"] == "held" and r.metrics["stop_reason"] == "refused"
    assert "refused" in r.metrics["reason"]
    assert len(r.ink.points("auto")) == 0


def test_nan_packets_are_rejected_and_reported():
    r = run_passive(dict(SHORT, channel=dict(corrupt=0.2)))
    m = r.metrics
    assert m["packets_rejected"] > 0
    assert m["stop_reason"] == "truncated" and m["takeover_true"] is True
    assert np.all(np.isfinite(r.ink.points()))


def test_corrupt_checkpoint_aborts_before_anything_moves(tmp_path):
    path = tmp_path / "skill.pt"
    path.write_bytes(b"PK\x03\x04 half a checkpoint")
    r = run_passive(dict(SHORT, checkpoint=str(path)))
    m = r.metrics
    assert m["outcome"] == "aborted" and "corrupt" in m["reason"]
    assert m["sim_time_s"] == 0.0 and len(r.ink.points()) == 0


def test_short_active_takeover():
    r = run_active(dict(truncate=12, release_fraction=0.45))
    m = r.metrics
    assert KEYS <= set(m) and {"skill", "probabilities_at_commit"} <= set(m)
    assert m["outcome"] == "held" and m["stop_reason"] == "truncated"
    assert m["skill"] == "s"
    assert abs(sum(m["probabilities_at_commit"].values()) - 1.0) < 1e-6
    assert 0 <= m["release_detection_ms"] < 100
    assert m["ink_error_mm"] < 5.0 and m["tracking_rms_mm"] < 2.0
    # classified live while dragged: committed to s before the release and ever since
    assert m["committed_at_release"] and m["skill_at_commit"] == "s"
    assert 0 < m["prompt_fraction_at_commit"] < 0.45
    # one probability: that of the classification the arm acted on, the console's too
    assert "probabilities" not in m and m["probabilities_at_commit"]["s"] > 0.5


def test_release_before_a_skill_is_recognisable_holds():
    r = run_active(dict(release_fraction=0.04))
    assert r.metrics["outcome"] == "held"
    assert r.metrics["stop_reason"].startswith("hold")
    assert "no skill recognisable" in r.message
    assert r.metrics["prompt_fraction_at_commit"] is None and not r.metrics["committed_at_release"]


def test_released_too_early_the_operator_is_told_to_keep_drawing():
    """With keep_drawing.retries, a release before the library commits is not the end: the
    arm stays compliant, the operator takes the pen again and draws on. With the default
    open-set rule the library commits only once the prompt fits well enough for how much of
    the skill it covers: drawn on three times (to 34 % of the skill) it still finds no skill,
    and the arm holds, drawing nothing, and says keep drawing; drawn on five times it commits
    and the arm follows."""
    r = run_active(dict(release_fraction=0.04, keep_drawing=dict(retries=3)))
    m = r.metrics
    assert m["keep_drawing"] == 3 and not m["committed_at_release"] and m.get("skill") is None
    assert m["outcome"] == "held" and m["stop_reason"] == "hold: no skill recognisable"
    assert "keep drawing: no skill fits (best s)" in r.message and not m.get("executed_samples")
    assert _held_still(r, tol=3e-3)       # a blot: the arm settling from the hand's last push
    m = run_active(dict(release_fraction=0.04, keep_drawing=dict(retries=8))).metrics
    assert m["keep_drawing"] == 5 and m["committed_at_release"] and m["skill"] == "s"
    assert m["executed_samples"] > 0


def test_keep_drawing_with_the_open_set_rule_off():
    """``open_set: null``: every prompt is some skill, so the library commits after one more
    stroke and the takeover follows it (here the gate then holds part-way, and says so)."""
    m = run_active(dict(release_fraction=0.04, keep_drawing=dict(retries=3), open_set=None)).metrics
    assert m["keep_drawing"] == 1 and m["committed_at_release"] and m["skill"] == "s"
    assert m["executed_samples"] > 0 and m["takeover_latency_ms"] == 1e3 * TICK
    assert m["outcome"] == "held" and m["stop_reason"] == "gated"
    assert m["reason"].startswith("held where the prediction stops being trusted")
    assert m["executed_samples"] == m["prediction_samples"] - m["gate_cut"]


def test_settings_are_checked_before_anything_is_simulated():
    with pytest.raises(ValueError, match=r"scenario\.channel\.loss=-0.1 must be in \[0, 1\)"):
        run_passive(dict(channel=dict(loss=-0.1)))
    with pytest.raises(ValueError, match=r"scenario\.skill=heart is not in the library"):
        run_active(dict(skill="heart"))


def test_a_run_checks_its_settings_once_and_builds_its_model_once(monkeypatch):
    """One takeover run: the scenario's settings resolved (and checked) once, the world's
    once, and one GeoGP built and fitted."""
    import p2a.sim.scenarios.base as base
    import p2a.sim.takeover.setup as setup
    from p2a.model.geogp import GeoGP

    calls = {"settings": 0, "world": 0, "built": 0, "fitted": 0}

    def counting(name, fn):
        def wrapper(*a, **k):
            calls[name] += 1
            return fn(*a, **k)
        return wrapper

    monkeypatch.setattr(base, "resolve_settings", counting("settings", base.resolve_settings))
    monkeypatch.setattr(base, "world_settings", counting("world", setup.world_settings))
    monkeypatch.setattr(GeoGP, "__init__", counting("built", GeoGP.__init__))
    monkeypatch.setattr(GeoGP, "fit", counting("fitted", GeoGP.fit))
    r = run_passive(SHORT)
    assert r.metrics["prediction_samples"] > 0, r.metrics["reason"]
    assert calls == {"settings": 1, "world": 1, "built": 1, "fitted": 1}


def test_the_active_library_takes_the_scenario_open_set(tmp_path):
    """``scenario.open_set``: the fitted library's rule; null also turns off the rule of a
    library loaded from a checkpoint, which otherwise keeps its own."""
    from types import SimpleNamespace

    from p2a.datasets.demos import load_demo
    from p2a.model.geogp import GeoGP
    from p2a.sim.scenarios.active import _library
    from p2a.skills.library import SkillLibrary
    from p2a.skills.open_set import load_open_set

    demos = {"s": load_demo("s"), "alpha": load_demo("alpha")}

    def setup(**sc):
        return SimpleNamespace(scenario=dict(dict(checkpoint=None, skill="s", open_set="default"), **sc),
                               model=GeoGP(), demos=demos)

    assert _library(setup())[0].open_set == load_open_set("default")
    assert _library(setup(open_set=None))[0].open_set is None
    lib = SkillLibrary()
    lib.add("s", demos["s"])
    lib.save(tmp_path / "lib.pt")
    assert _library(setup(checkpoint=str(tmp_path / "lib.pt")))[0].open_set == lib.open_set
    assert _library(setup(checkpoint=str(tmp_path / "lib.pt"), open_set=None))[0].open_set is None
