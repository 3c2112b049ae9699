"""A scenario added through the extension point only: the one module-level definition below
(a schema, where its shape lies, how it runs) and :func:`register`; no other file knows it.
It then runs end to end through the takeover app's Python entry point, in a few seconds."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import experiments.takeover as app
from p2a.sim.physics.reference import PathReference
from p2a.sim.scenarios import Scenario, register
from p2a.sim.scenarios.registry import get, help_text
from p2a.sim.takeover.outcome import Stop
from p2a.sim.takeover.report import finish, run_in_world
from p2a.sim.takeover.settings import SettingError, TakeoverSettings, number, setting, text

CONF = Path(__file__).resolve().parents[3] / "conf"


# ---------------------------------------------------------------- the whole toy scenario
@dataclass
class LineSettings(TakeoverSettings):
    """The robot draws a straight line of ``length`` m through the board's centre by itself."""

    name: str = setting("toy_line", text)
    length: float = setting(0.05, number(0.0, 0.2, lo_open=True))


class Line(Scenario):
    name, schema, summary = "toy_line", LineSettings, "a toy: the arm draws a short straight line"

    def place(self, sc, board):
        half = sc["length"] / 2
        line = np.column_stack([np.linspace(-half, half, 11), np.zeros(11)])
        return {"demo": line}, line, "demo"

    def run(self, setup, frame_hook=None):
        return run_in_world(setup, {"scenario": self.name}, lambda s: (s.model, 0.0), _draw,
                            frame_hook, "model")


def _draw(setup, world, model, metrics, wall0):
    line, sc = setup.intended, setup.scenario
    world.place(line[0])
    knots = np.column_stack([line, np.zeros(len(line))])
    err = world.follow(PathReference(knots, dt=sc["sample_dt"], ramp=sc["ramp"], t0=world.t),
                       "auto", track=True)
    metrics["tracking_rms_mm"] = float(np.sqrt(np.mean(err ** 2)) * 1e3)
    return finish(setup, world, metrics, Stop("done", "drew the line"), "done", wall0,
                  prediction=line, takeover_at=line[0])


LINE = register(Line())
# -------------------------------------------------------------------------------------


def _cfg(*overrides):
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        return compose("takeover", overrides=["scenario=toy_line", *overrides])


def test_the_toy_scenario_is_known_by_name_and_typed_by_its_schema():
    assert get("toy_line") is LINE and "toy_line " in help_text()
    cfg = _cfg("scenario.length=0.04")
    assert cfg.scenario.name == "toy_line" and cfg.scenario.length == 0.04
    with pytest.raises(SettingError, match=r"scenario\.length=0\.5 must be in \(0, 0\.2\]"):
        app.run(_cfg("scenario.length=0.5"), Path("/nonexistent"))   # checked before anything


def test_the_toy_scenario_runs_end_to_end_through_the_app(tmp_path):
    result = app.run(_cfg("scenario.length=0.04", "goals.takeover_latency_ms=null"), tmp_path)
    m = result.metrics
    assert m["scenario"] == "toy_line" and m["stop_reason"] == "done", m["reason"]
    assert m["outcome"] == "completed" and m["ink_coverage"] > 0.9 and m["ink_error_mm"] < 1.0
    assert (tmp_path / "metrics.json").exists() and (tmp_path / "takeover.png").stat().st_size > 0
    assert app.console_line("toy_line", m).startswith("toy_line: completed — drew the line")
