"""Scenario settings: defaults, and a one-line error naming the key and value."""

import pytest

from p2a.sim.scenarios.registry import get
from p2a.sim.takeover.outcome import Goals, Stop, ink_coverage, judge
from p2a.sim.takeover.settings import SettingError


def resolve_scenario(name, overrides=None):
    return get(name).settings(overrides)


def prepare(name, scenario=None, sim=None, goals=None, model=None):
    return get(name).prepare(scenario, sim, goals, model)


def test_defaults_pass_and_overrides_merge():
    sc = resolve_scenario("passive", {"channel": {"loss": 0.2}, "cut_fraction": None})
    assert sc["channel"] == dict(latency=0.05, jitter=0.01, loss=0.2, seed=0, corrupt=0.0)
    assert sc["cut_fraction"] is None and sc["watchdog"]["connect_timeout"] == 1.0
    assert resolve_scenario("active")["skill"] == "s"


@pytest.mark.parametrize("name, over, msg", [
    ("passive", {"channel": {"loss": 1.0}}, "scenario.channel.loss=1.0 must be in [0, 1)"),
    ("passive", {"channel": {"seed": 1.5}}, "scenario.channel.seed=1.5 must be an integer >= 0"),
    ("passive", {"channel": {"lose": 0.1}}, "scenario.channel.lose=0.1 is not a setting"),
    ("passive", {"wobble": 1}, "scenario.wobble=1 is not a setting"),
    ("passive", {"cut_fraction": 1.2}, "scenario.cut_fraction=1.2 must be in [0, 1]"),
    ("passive", {"draw_demo": "yes"}, "scenario.draw_demo=yes must be true or false"),
    ("passive", {"intended": {"at": [0.1]}}, "scenario.intended.at=[0.1] must be a list of 2"),
    ("passive", {"intended": {"scale": float("nan")}}, "scenario.intended.scale=nan must be > 0"),
    ("passive", {"truncate": 0}, "scenario.truncate=0 must be an integer >= 1"),
    ("passive", {"watchdog": {"false_alarm": 0}}, "false_alarm=0 must be in (0, 1)"),
    ("active", {"library": {"zorro": [0, 0]}}, "scenario.library=zorro is not a bundled demo"),
    ("active", {"release": {"release_force": 2.0}}, "must be below release.hold_force=1"),
    ("passive", {"gate": {"slow_fraction": 0.5}},
     "scenario.gate.slow_fraction=0.5 must not exceed gate.max_fraction=0.3"),
    ("active", {"gate": {"level": 1.0}}, "scenario.gate.level=1.0 must be in (0, 1)"),
    ("passive", {"max_std": 0.1}, "scenario.max_std=0.1 is not a setting"),
    ("spatial", {"shape": "circle"}, "scenario.shape=circle is not a space curve"),
    ("spatial", {"checkpoint": "x.pt"}, "scenario.checkpoint=x.pt is not a setting"),
    ("active", {"keep_drawing": {"retries": -1}}, "keep_drawing.retries=-1 must be an integer >= 0"),
])
def test_bad_settings_name_key_and_value(name, over, msg):
    with pytest.raises(SettingError) as e:
        resolve_scenario(name, over)
    assert msg in str(e.value) and "\n" not in str(e.value)


def test_world_goals_and_model_are_checked_too():
    with pytest.raises(SettingError, match=r"sim\.robot\.joint_noise=-1 must be >= 0"):
        prepare("passive", sim={"robot": {"joint_noise": -1}})
    with pytest.raises(SettingError, match=r"sim\.robot\.model_every=0 must be an integer >= 1"):
        prepare("passive", sim={"robot": {"model_every": 0}})
    with pytest.raises(SettingError, match=r"sim\.wobble"):
        prepare("passive", sim={"wobble": 1})
    with pytest.raises(SettingError, match=r"goals\.tracking_rms_mm=0 must be > 0"):
        prepare("passive", goals={"tracking_rms_mm": 0})
    with pytest.raises(SettingError, match=r"^model=no_such_preset is not a usable model"):
        prepare("passive", model="no_such_preset")
    with pytest.raises(SettingError, match=r"sim\.board\.margin=0.3 leaves no drawable area"):
        prepare("passive", sim={"board": {"margin": 0.3}})


def test_a_run_that_misses_a_goal_is_never_completed():
    done = Stop("done", "executed the whole continuation")
    ok = dict(ink_error_mm=0.7, tracking_rms_mm=0.1, takeover_latency_ms=20.0, ink_coverage=0.99)
    assert judge(done, ok, Goals()).outcome == "completed"
    for key, bad in [("ink_error_mm", 5.3), ("tracking_rms_mm", 36.6),
                     ("takeover_latency_ms", 51.0), ("ink_coverage", 0.4),
                     ("ink_error_mm", float("nan"))]:
        v = judge(done, dict(ok, **{key: bad}), Goals())
        assert v.outcome == "held" and v.missed and "missed:" in v.reason
        assert "completed" not in v.reason
    v = judge(done, dict(ok, takeover_true=False), Goals())
    assert v.outcome == "held" and "false alarm" in v.reason
    assert judge(Stop("aborted", "reflex"), ok, Goals()).outcome == "aborted"
    # a goal set to None is not judged; a metric that does not apply (None) is skipped
    assert judge(done, dict(ok, ink_coverage=0.1), Goals(ink_coverage=None)).outcome == "completed"
    assert judge(done, dict(ok, tracking_rms_mm=None), Goals()).outcome == "completed"


def test_missing_strokes_count_against_coverage():
    line = [[0.0, 0.0], [0.1, 0.0]]
    full = [[x, 0.0015] for x in [i / 1000 for i in range(101)]]
    assert ink_coverage(full, line) == 1.0
    assert ink_coverage(full[:30] + full[70:], line) == pytest.approx(0.6, abs=0.02)
    assert ink_coverage([[x, 0.0025] for x, _ in full], line) == 0.0   # too far: not inked
    assert ink_coverage([], line) == 0.0


def test_checking_settings_loads_neither_torch_nor_matplotlib():
    """The apps check every setting first; that takes neither torch, GPyTorch nor matplotlib
    (a bad key is told in about a second, not after their multi-second imports)."""
    import subprocess
    import sys

    code = ("import sys\n"
            "from p2a.sim.scenarios.registry import get, store_schemas\n"
            "from p2a.sim.takeover.settings import SettingError\n"
            "from p2a.sim.takeover.setup import goal_settings, world_settings\n"
            "store_schemas(); get('passive').settings(); world_settings({}); goal_settings(None)\n"
            "try:\n"
            "    get('passive').settings({'channel': {'loss': 2.0}})\n"
            "except SettingError as e:\n"
            "    print(e)\n"
            "print(sorted(m for m in ('torch', 'gpytorch', 'matplotlib') "
            "if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert out == ["scenario.channel.loss=2.0 must be in [0, 1)", "[]"]
