"""The spatial (3-D) takeover: learn a space curve by guiding the arm, complete a moved copy."""

import copy

import numpy as np
import pytest

from p2a.sim.scenarios.registry import get, run_spatial
from p2a.sim.takeover.settings import SettingError
from p2a.sim.takeover.setup import TAKEOVER_MODEL

MODEL = copy.deepcopy(TAKEOVER_MODEL)   # the takeover apps' model
# The latency goal is wall time (the machine's): the app and the perf benchmark judge it.
UNTIMED = {"takeover_latency_ms": None}


@pytest.fixture(scope="module")
def nominal():
    return run_spatial(model=MODEL, goals=UNTIMED)


def test_nominal_spatial_takeover_completes_in_3d(nominal):
    """Measured (``python -m experiments.takeover scenario=spatial``): path error 0.18 mm,
    coverage 1.00, tracking 0.05 mm RMS, takeover 32 ms."""
    m = nominal.metrics
    assert m["outcome"] == "completed", m["reason"]
    assert m["path_error_mm"] <= 5.0 and m["tracking_rms_mm"] <= 2.0
    assert m["takeover_latency_ms"] > 0 and m["path_coverage"] >= 0.95
    assert nominal.prompt.shape[1] == 3 and nominal.prediction.shape[1] == 3
    trace = nominal.extra["trace"]
    assert trace.shape[1] == 3 and trace[:, 2].min() > 0.02     # in the air: no ink
    assert nominal.demos["learned"].shape[1] == 3
    assert m["real_time_factor"] > 0 and m["takeover_true"] is True


def test_a_truncated_spatial_takeover_is_held_not_completed():
    m = run_spatial({"truncate": 5}, model=MODEL).metrics
    assert m["outcome"] == "held" and m["stop_reason"] == "truncated"
    assert m["path_coverage"] < 0.95


def test_the_copy_is_moved_turned_tilted_and_scaled():
    s = get("spatial").prepare()
    demo, copy = s.demos["demo"], s.intended
    assert demo.shape == copy.shape and demo.shape[1] == 3
    ratio = np.linalg.norm(np.diff(copy, axis=0), axis=1) / np.linalg.norm(np.diff(demo, axis=0), axis=1)
    assert np.allclose(ratio, s.scenario["intended"]["scale"])
    normal_demo = np.linalg.svd(demo - demo.mean(0))[2][-1]
    normal_copy = np.linalg.svd(copy - copy.mean(0))[2][-1]
    assert abs(normal_demo @ normal_copy) < 0.999      # not just turned in the board's plane


@pytest.mark.parametrize("override, key", [
    ({"demo_at": [-0.12, 0.0, 0.01]}, "scenario.demo_at"),
    ({"shape": "star5"}, "scenario.shape"),
    ({"intended": {"at": [0.5, 0.0, 0.1]}}, "scenario.intended"),
])
def test_bad_spatial_settings_are_refused_before_simulating(override, key):
    with pytest.raises(SettingError, match=key.replace(".", r"\.")):
        get("spatial").prepare(override)
