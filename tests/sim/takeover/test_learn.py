"""Learning from use: only a run the operator finished themselves adds a rendition."""

import numpy as np
import pytest

from p2a import GeoGP, SkillLibrary
from p2a.sim.scenarios.registry import run_active, run_passive
from p2a.sim.takeover.learn import learn_from_run, learnable

# the operator draws the whole "s" at twice the pace: the link is never cut
FINISHED = dict(demo="s", draw_demo=False, cut_fraction=None, operator=dict(speed=2.0))
TAKEN_OVER = dict(demo="s", draw_demo=False, cut_fraction=0.35, truncate=5)


@pytest.fixture(scope="module")
def finished():
    return run_passive(FINISHED)


def test_a_run_the_operator_finished_adds_their_trace(finished, tmp_path):
    assert finished.metrics["stop_reason"] == "operator finished"
    assert learnable(finished) == ("demo", "the operator finished it")
    path = tmp_path / "sub" / "learned.pt"
    m = learn_from_run(finished, path)
    assert m["learned_rendition"] is True and m["renditions"] == 2
    assert m["learn_checkpoint"] == str(path) and m["learned_skill"] == "demo"
    back = GeoGP.load(path)
    assert len(back.renditions) == 2
    np.testing.assert_array_equal(back.renditions[1], finished.prompt)   # what the operator drew
    assert len(finished.prompt) > 40
    prompt = finished.prompt[:30]
    assert back.predict(prompt).positions.shape[1] == 2


def test_a_run_the_robot_took_over_adds_nothing(tmp_path):
    r = run_passive(TAKEN_OVER)
    assert r.metrics["executed_samples"] > 0
    path = tmp_path / "learned.pt"
    path.write_bytes(b"the old checkpoint")
    m = learn_from_run(r, path)
    assert m["learned_rendition"] is False and m["learn_checkpoint"] is None
    assert m["learn_reason"] == "the robot drew part of it" and m["renditions"] == 1
    assert path.read_bytes() == b"the old checkpoint"
    assert len(r.extra["model"].renditions) == 1


def test_active_run_drawn_to_the_end_adds_a_rendition_to_the_library(tmp_path):
    r = run_active(dict(release_fraction=1.0))
    assert r.metrics["skill"] == "s" and r.metrics.get("executed_samples") is None
    m = learn_from_run(r, tmp_path / "lib.pt")
    assert m["learned_rendition"] is True and m["learned_skill"] == "s" and m["renditions"] == 2
    lib = SkillLibrary.load(tmp_path / "lib.pt")
    assert lib.renditions("s") == 2 and lib.renditions("alpha") == 1
    np.testing.assert_array_equal(lib["s"].renditions[1], r.prompt)


def test_active_run_let_go_early_adds_nothing(tmp_path):
    r = run_active(dict(release_fraction=0.45, truncate=5))
    m = learn_from_run(r, tmp_path / "lib.pt")
    assert m["learned_rendition"] is False and not (tmp_path / "lib.pt").exists()
    assert m["renditions"] == 1
