"""The Hydra app experiments/draw.py, its config and GuiConfig."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

import experiments.draw  # noqa: F401  (registers the draw app's schema)
from p2a.gui.config import GuiConfig, model_fields

CONF = str(Path(__file__).resolve().parents[2] / "conf")


def cfg_for(*overrides):
    with initialize_config_dir(config_dir=CONF, version_base=None):
        return compose(config_name="draw", overrides=list(overrides))


def test_config_builds_a_gui_config():
    cfg = cfg_for("gui.pen_speed=0.05", "gui.end_pause_s=0.6")
    gui = GuiConfig.from_any(cfg.gui)
    assert gui.pen_speed == 0.05 and gui.board_size == 0.2
    assert gui.end_pause_s == 0.6 and GuiConfig().end_pause_s == 1.0
    assert model_fields(cfg.model) == {"preset": "default", "alignment": {
        "name": "procrustes", "pace_range": None, "pace_weight": 0.0}}  # no tempo prior in the GUI
    assert model_fields(cfg_for("model=geogp_paper").model) == {"preset": "paper"}
    with pytest.raises(ValueError, match="needs a GeoGP"):
        model_fields(cfg_for("model=cartesian_gp").model)


def test_scripted_start_up(tmp_path):
    from experiments.draw import build

    session = tmp_path / "s.pt"
    cfg = cfg_for(
        "demos=[alpha,s]",
        "prompt.demo=s",
        "overlays=[baseline]",
        f"gui.session={session}",
        "gui.live_max_steps=30",
    )
    fig = plt.figure()
    try:
        app = build(cfg, fig=fig)
        assert app.library.names == ["alpha", "s"]
        assert app.completion.skill == "s" and app.completion.baseline is not None
        assert app.view.completion.get_xydata().shape[0] > 10
        app.save()
        fig2 = plt.figure()
        app2 = build(cfg_for(f"session={session}"), fig=fig2)
        assert app2.library.names == ["alpha", "s"]
        np.testing.assert_allclose(app2.completion.prediction.positions, app.completion.prediction.positions)
        bad = tmp_path / "bad.pt"
        bad.write_text("nope")
        app3 = build(cfg_for(f"session={bad}"), fig=plt.figure())
        assert "not a readable session file" in app3.message  # no traceback at start-up
    finally:
        plt.close("all")


@pytest.mark.parametrize(
    "bad, match",
    [
        ({"pen_speed": 0}, "pen_speed"),
        ({"board_size": -1}, "board_size"),
        ({"min_prompt": 0}, "min_prompt"),
        ({"end_pause_s": 0}, "end_pause_s must be a positive number"),
        ({"nonsense": 1}, "Key .nonsense. not in .GuiConfig."),
    ],
)
def test_bad_gui_config(bad, match):
    with pytest.raises(ValueError, match=match):
        GuiConfig.from_any(bad)


def test_paper_alignment_overlay_shows_checkpoints():
    from experiments.draw import build

    cfg = cfg_for(
        "model=geogp_paper",
        "demos=[alpha]",
        "prompt.demo=alpha",
        "prompt.fraction=0.6",
        "overlays=[alignment]",
        "gui.open_set=null",   # a 0.8 x prompt at the pen speed: the default rule refuses it
    )
    try:
        app = build(cfg, fig=plt.figure())
        assert app.completion.prediction.info["alignment"] == "paper"
        n = len(app.completion.prediction.info["checkpoints"])
        assert n > 0
        assert app.view.checkpoints.get_xydata().shape == (n, 2)
        assert app.view.partners.get_xydata().shape == (n, 2)
        assert f"checkpoints reached {n}" in app.view.info.get_text()
        assert app.view.heading.get_visible()
    finally:
        plt.close("all")
