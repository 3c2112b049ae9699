"""The drawing GUI driven by synthetic mouse and key events (Agg backend)."""

from __future__ import annotations

import re

import numpy as np
import pytest

LEFT, RIGHT = 1, 3  # mouse buttons


def teach(drv, demo, name=None):
    """Draw ``demo`` with the left mouse, train it, optionally rename it."""
    drv.stroke(demo, LEFT)
    drv.key("t")
    if name is not None:
        drv.key("m")
        drv.type(name)
        drv.key("enter")


def test_draw_train_prompt_completes(make_app, alpha, moved):
    app, drv = make_app()
    drv.stroke(alpha, LEFT)
    assert app.view.pending.get_xydata().shape[0] > 10  # the demo is on the board
    drv.key("t")
    assert app.library.names == ["skill1"]
    assert "trained 'skill1'" in app.message
    assert app.view.skill_lines["skill1"].get_xydata().shape[0] > 100
    assert app.view.pending.get_xydata().shape[0] == 0

    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    comp = app.completion
    assert comp is not None and comp.skill == "skill1"
    line = app.view.completion.get_xydata()
    assert line.shape[0] > 10 and np.all(np.isfinite(line))
    np.testing.assert_allclose(line[0], comp.prompt[-1])  # starts where the prompt stops
    # it heads for the moved demo's end, not somewhere else
    target = moved.apply(app.demos["skill1"])[-1]
    closest = np.linalg.norm(line - target, axis=1).min()
    assert closest < 0.2 * np.linalg.norm(line[0] - target)
    assert app.view.stop.get_xydata().shape == (1, 2)
    assert app.view.skill_label.get_text().startswith("skill1  p = 1.00")
    assert app.view.panel.get_title() == "recognised: skill1"
    assert "p(skill1) = 1.00" in app.view.info.get_text()
    assert not app.view.baseline.get_xydata().size  # overlays start off


def test_two_skills_recognised_with_probabilities(make_app, alpha, letter_s, moved):
    app, drv = make_app()
    teach(drv, alpha, "alpha")
    drv.key("n")
    teach(drv, letter_s, "s")
    assert app.library.names == ["alpha", "s"]
    drv.stroke(moved.apply(letter_s[:40]), RIGHT)
    probs = app.completion.classification.probabilities
    assert app.completion.skill == "s" and probs["s"] > 0.9
    assert app.view.skill_label.get_text().startswith("s  p =")
    bars = [round(b.get_width(), 6) for b in app.view.panel.patches]
    assert bars == [round(probs["alpha"], 6), round(probs["s"], 6)]
    shown = [t.get_text() for t in app.view.panel.texts]
    assert f"{probs['s']:.2f}" in shown


def test_overlays_baseline_replay_alignment(make_app, alpha, moved):
    app, drv = make_app()
    teach(drv, alpha)
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    drv.key("b")
    assert app.show_baseline and app.completion.baseline is not None
    base = app.view.baseline.get_xydata()
    assert 2 < base.shape[0] <= app.completion.prediction.positions.shape[0] + 1  # same horizon
    np.testing.assert_allclose(base[0], app.completion.prompt[-1])
    drv.key("r")
    assert app.view.replay.get_xydata().shape[0] > 1
    drv.key("a")
    assert app.view.heading.get_visible()
    assert app.view.aligned_demo.get_xydata().shape[0] == len(app.demos["skill1"])
    info = app.view.info.get_text()
    m = re.search(r"scale ([0-9.]+), rotation ([-0-9.]+) deg", info)
    assert m, info
    assert float(m.group(1)) == pytest.approx(0.75, abs=0.02)  # the moved prompt's scale
    assert float(m.group(2)) == pytest.approx(np.degrees(0.5), abs=2.0)  # and rotation
    drv.key("b")
    assert not app.view.baseline.get_xydata().size
    assert "overlays: replay, alignment" in app.view.info.get_text()


def test_save_clear_load_restores_library_and_prediction(make_app, alpha, letter_s, moved):
    app, drv = make_app()
    teach(drv, alpha, "alpha")
    drv.key("n")
    teach(drv, letter_s, "s")
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    before = app.completion.prediction.positions.copy()
    probs = dict(app.completion.classification.probabilities)
    drv.key("s")
    assert "saved 2 skills" in app.message
    drv.key("c")
    assert app.library.names == [] and app.completion is None
    assert not app.view.completion.get_xydata().size and not app.view.skill_lines
    drv.key("l")
    assert app.library.names == ["alpha", "s"]
    assert sorted(app.view.skill_lines) == ["alpha", "s"]
    np.testing.assert_allclose(app.completion.prediction.positions, before, atol=1e-12)
    assert app.completion.classification.probabilities == pytest.approx(probs)
    assert app.view.completion.get_xydata().shape[0] == len(before) + 1


def test_live_completion_while_drawing_is_throttled(make_app, alpha, moved):
    app, drv = make_app(live_rate=0.5)  # at most one live update per 2 s
    teach(drv, alpha)
    calls = []
    real = app.completer.complete

    def counting(*a, **k):
        calls.append(k.get("baseline"))
        return real(*a, **k)

    app.completer.complete = counting
    drv.stroke(moved.apply(alpha[:35]), RIGHT, release=False)
    assert len(calls) == 1  # once enough samples arrived, then throttled
    assert app.completion is not None and app.message.endswith("...")
    assert len(app.completion.prediction.positions) <= app.cfg.live_max_steps
    # lifting the pen no longer ends the prompt: it is completed as it stands (live) ...
    drv._mouse("button_release_event", moved.apply(alpha[34]), RIGHT)
    assert len(calls) == 2 and app.drawing is not None and "(pen up)" in app.message
    drv.key("enter")   # ... and in full when the drawing ends (Enter, or gui.end_pause_s)
    assert len(calls) == 3 and app.drawing is None and not app.message.endswith("...")


def test_errors_go_to_the_status_line_and_keep_the_drawing(make_app, alpha, tmp_path):
    app, drv = make_app()
    drv.stroke(alpha[:20], RIGHT)  # prompt before any skill
    assert "nothing trained yet" in app.message
    assert app.view.prompt.get_xydata().shape[0] > 5  # the prompt stays
    drv.key("t")
    assert "no demo to train" in app.message
    drv.stroke(alpha[:4], LEFT)
    drv.key("t")
    assert "demo too short" in app.message and app.pending is not None
    drv.stroke(alpha, LEFT)
    drv.key("t")
    # the prompt drawn before training is completed now
    assert app.completion is not None and "re-completed" in app.message
    drv.stroke(alpha[:2], RIGHT)
    assert "prompt too short" in app.message
    assert app.view.prompt.get_xydata().shape[0] >= 2

    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"this is not a session")
    app.cfg.session = str(bad)
    drv.key("l")
    assert "not a readable session file" in app.message
    assert app.library.names == ["skill1"]  # unchanged
    app.cfg.session = str(tmp_path / "missing.pt")
    drv.key("l")
    assert "does not exist" in app.message
    app.cfg.session = str(tmp_path / "no_such_dir" / "x" / "s.pt")
    (tmp_path / "no_such_dir").write_text("a file, not a folder")
    drv.key("s")
    assert "saved" not in app.message and app.view.status.get_text().startswith("! ")
    assert app.library.names == ["skill1"]


def test_unexpected_exception_is_reported_not_raised(make_app, alpha, moved):
    app, drv = make_app()
    teach(drv, alpha)

    def boom(*a, **k):
        raise RuntimeError("kaputt")

    app.completer.complete = boom
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    assert "internal error: RuntimeError: kaputt" in app.message
    assert app.prompt is not None and len(app.prompt) > 10


def test_rename_new_skill_and_discard_guard(make_app, alpha, letter_s):
    app, drv = make_app()
    teach(drv, alpha)
    drv.key("m")
    drv.type("alfa")
    drv.key("backspace", "backspace")
    drv.type("pha")
    assert "rename 'skill1' to: alpha_" in app.message
    drv.key("enter")
    assert app.library.names == ["alpha"] and app.current == "alpha"
    assert "alpha" in app.view.skill_lines and "skill1" not in app.view.skill_lines
    drv.key("m", "x", "escape")
    assert app.library.names == ["alpha"] and "cancelled" in app.message
    drv.key("n")
    assert app.current == "skill1"
    drv.stroke(letter_s, LEFT)
    drv.key("n")  # untrained demo: the first n only warns
    assert "not trained" in app.message and app.pending is not None
    drv.key("t")
    assert app.library.names == ["alpha", "skill1"]
    drv.key("m")
    drv.type("alpha")
    drv.key("enter")
    assert "already is a skill called 'alpha'" in app.message
    assert app.library.names == ["alpha", "skill1"]
    drv.key("n")
    drv.stroke(alpha, LEFT)
    drv.key("n", "n")  # second n discards
    assert app.pending is None and app.library.names == ["alpha", "skill1"]


def test_panel_click_selects_skill(make_app, alpha, letter_s):
    app, drv = make_app()
    teach(drv, alpha, "alpha")
    drv.key("n")
    teach(drv, letter_s, "s")
    ax = app.view.panel
    x, y = ax.transData.transform((0.5, 0))
    from matplotlib.backend_bases import MouseEvent

    drv.canvas.callbacks.process(
        "button_press_event", MouseEvent("button_press_event", drv.canvas, x, y, button=1)
    )
    assert app.current == "alpha"
    assert any(t.get_text() == "> alpha" for t in ax.get_yticklabels())


def test_clear_undo_export_help(make_app, alpha, moved, tmp_path):
    app, drv = make_app()
    teach(drv, alpha)
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    before = app.completion.prediction.positions.copy()
    drv.key("c")
    assert app.library.names == [] and app.prompt is None
    drv.key("u")
    assert app.library.names == ["skill1"]
    np.testing.assert_allclose(app.completion.prediction.positions, before)
    drv.key("u")
    assert "nothing to undo" in app.message
    drv.key("e")
    png = tmp_path / "board.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not app.view.help.get_visible()
    drv.key("h")
    text = app.view.help.get_text()
    assert app.view.help.get_visible()
    for k in ["t ", "n ", "m ", "b ", "r ", "a ", "s / l", "e ", "c ", "u ", "h "]:
        assert k in text, k
    drv.key("h")
    assert not app.view.help.get_visible()


def test_matplotlib_default_keys_are_disconnected(make_app, alpha):
    import matplotlib.pyplot as plt

    app, drv = make_app()
    teach(drv, alpha)
    drv.key("l")  # matplotlib's default would switch the y axis to log scale
    assert app.view.board.get_yscale() == "linear"
    plt.close(app.fig)


def test_ambiguous_is_shown(make_app, alpha, moved):
    app, drv = make_app()
    app.teach("alpha", alpha)
    app.teach("alpha_again", alpha)  # identical skills cannot be told apart
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    assert app.completion.classification.ambiguous
    assert app.view.skill_label.get_text().startswith("ambiguous: alpha")
    assert app.view.panel.get_title() == "ambiguous"
    assert app.message.startswith("ambiguous")
    assert app.view.completion.get_xydata().shape[0] > 10  # still completes with the best
    assert not app.completion.classification.committed
    assert any(n.endswith("keep drawing") for n in app.completion.notes)   # a guess, said so


def test_relative_speed_samples_a_small_prompt_like_its_demo(make_app, alpha):
    from p2a.geometry.similarity import Similarity

    small = Similarity(0.7, -0.4, np.array([0.01, 0.0]))
    app, drv = make_app(relative_speed=True)
    teach(drv, alpha)
    drv.stroke(small.apply(alpha[:35]), RIGHT)
    comp = app.completion
    assert any("x pen speed" in n for n in comp.notes)
    assert "x pen speed" in app.view.info.get_text()
    step = np.linalg.norm(np.diff(comp.prompt[:-1], axis=0), axis=1)
    np.testing.assert_allclose(step, 0.7 * app.cfg.pen_speed * app.cfg.dt, rtol=0.03)
    app.cfg.relative_speed = False  # the plain pen speed
    app.update_completion()
    step = np.linalg.norm(np.diff(app.completion.prompt[:-1], axis=0), axis=1)
    np.testing.assert_allclose(step, app.cfg.pen_speed * app.cfg.dt, rtol=0.01)  # chords
    assert not app.completion.notes


def _ticks(app):
    return [t.get_text() for t in app.view.panel.get_yticklabels()]


def test_drawing_a_skill_again_adds_a_rendition(make_app, alpha, letter_s, moved):
    app, drv = make_app()
    teach(drv, alpha, "alpha")
    assert app.library.renditions("alpha") == 1 and _ticks(app) == ["> alpha"]
    drv.stroke(0.9 * alpha + 0.005, LEFT)           # alpha is current: drawn again
    assert "t: add it as rendition 2" in app.message
    drv.key("t")
    assert app.library.renditions("alpha") == 2 and app.library.names == ["alpha"]
    assert "added rendition 2 to 'alpha'" in app.message
    assert _ticks(app) == ["> alpha ×2"]
    assert app.view.skill_labels["alpha"].get_text() == "alpha ×2"
    assert len(app.view.rendition_lines["alpha"]) == 1
    # a new drawing named like a trained skill becomes its next rendition, not a refusal
    drv.key("n")
    drv.stroke(1.1 * alpha - 0.004, LEFT)
    drv.key("m")
    drv.type("alpha")
    drv.key("enter")
    assert app.current == "alpha" and "t adds this drawing as its rendition 3" in app.message
    drv.key("t")
    assert app.library.renditions("alpha") == 3 and app.library.names == ["alpha"]
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    assert app.completion.skill == "alpha"
    assert app.view.skill_label.get_text().startswith("alpha ×3  p = ")
    assert "skill  alpha ×3" in app.view.info.get_text()
    # a trained skill renamed onto another is still refused
    drv.key("n")
    teach(drv, letter_s, "s")
    drv.key("m")
    drv.type("alpha")
    drv.key("enter")
    assert "already is a skill called 'alpha'" in app.message
    assert app.library.names == ["alpha", "s"] and app.library.renditions("s") == 1
    # T: the drawing becomes the skill's only rendition
    drv.stroke(letter_s * 0.95, LEFT)
    drv.key("T")
    assert app.library.renditions("s") == 1 and "trained 's'" in app.message


def test_a_predicted_completion_is_never_learned(make_app, alpha, moved):
    app, drv = make_app()
    teach(drv, alpha, "alpha")
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    comp = app.completion
    assert comp is not None and len(comp.prediction.positions) > 10
    drv.key("t")                                    # the prompt and its completion are no demo
    assert "no demo to train" in app.message and app.library.renditions("alpha") == 1
    drv.stroke(0.9 * alpha + 0.005, LEFT)
    drawn = app.pending.value(app.cfg.pen_speed, app.cfg.dt)   # one stroke: its (T, 2) array
    drv.key("t")                                    # learned: the left-mouse stroke, as drawn
    assert app.library.renditions("alpha") == 2
    learned = app.library["alpha"].renditions[1]
    np.testing.assert_array_equal(learned, drawn)
    assert not np.isin(comp.path, learned).all(axis=1).any()   # no predicted point in it
    np.testing.assert_array_equal(app.library["alpha"].renditions[0], app.demos["alpha"])


def test_session_keeps_the_renditions(make_app, alpha, tmp_path):
    app, drv = make_app()
    teach(drv, alpha, "alpha")
    drv.stroke(0.9 * alpha + 0.005, LEFT)
    drv.key("t")
    before = [r.copy() for r in app.library["alpha"].renditions]
    drv.key("s", "c")
    assert app.library.names == []
    drv.key("l")
    assert app.library.renditions("alpha") == 2 and _ticks(app) == ["> alpha ×2"]
    for a, b in zip(app.library["alpha"].renditions, before, strict=True):
        np.testing.assert_array_equal(a, b)
    assert app.view.skill_labels["alpha"].get_text() == "alpha ×2"
    drv.stroke(1.1 * alpha, LEFT)                   # learning goes on after a load
    drv.key("t")
    assert app.library.renditions("alpha") == 3


def test_window_title_tube_label_and_width(make_app, alpha, moved):
    app, drv = make_app()
    assert app.fig.canvas.manager.get_window_title() == "p2a: draw, teach and complete skills"
    labels = [t.get_text() for t in app.view.board.get_legend().get_texts()]
    assert "95 % tube" in labels and not any("σ" in t for t in labels)
    teach(drv, alpha)
    drv.stroke(moved.apply(alpha[:35]), RIGHT)
    pred = app.completion.prediction
    band = app.view.band.get_xy()
    H = len(pred.positions) + 1                      # the band starts at the prompt's end
    half = np.linalg.norm(band[:H] - band[2 * H - 1:H - 1:-1], axis=1) / 2
    np.testing.assert_allclose(half[1:], pred.tube(0.95), rtol=1e-9)   # the calibrated half-width


def test_bundled_demos_are_laid_out_side_by_side():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
    from experiments.draw import laid_out
    from p2a.datasets.demos import load_demo

    names = ["alpha", "s", "heart", "spiral", "treble_clef"]
    placed = laid_out([load_demo(n) for n in names], 0.2)
    boxes = [(p.min(axis=0), p.max(axis=0)) for p in placed]
    assert all(lo.min() >= -0.1 and hi.max() <= 0.1 for lo, hi in boxes)      # on the board
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            (a0, a1), (b0, b1) = boxes[i], boxes[j]
            assert np.any(a1 < b0) or np.any(b1 < a0)                          # no overlap


# ---------------------------------------------------------------- the open-set rule (default)
def test_a_shape_not_in_the_library_is_shown_unknown(make_app, alpha, letter_s):
    """With the GUI's default open-set rule a prompt of a shape no skill holds is not
    completed: the status line, the panel and the info box say "unknown" and name the best
    fit; a prompt of a trained skill drawn at its size still completes."""
    from p2a.datasets.demos import load_demo
    from p2a.gui.config import GuiConfig

    assert GuiConfig().open_set == "default"
    app, drv = make_app(rule=True)
    assert app.library.open_set is not None
    teach(drv, alpha, "alpha")
    drv.key("n")
    teach(drv, letter_s, "s")
    heart = load_demo("heart")[::2][:80]
    drv.stroke(heart, RIGHT)
    assert app.completion is None and app.unknown is not None and app.unknown.skill is None
    assert app.message.startswith("unknown: no skill fits") and app.unknown.best in app.message
    assert not app.view.status.get_text().startswith("!")   # a state, not an error
    assert app.view.panel.get_title() == f"unknown (best fit: {app.unknown.best})"
    assert app.view.info.get_text().startswith("unknown")
    assert not app.view.completion.get_xydata().size        # nothing drawn as a known skill
    drv.stroke(letter_s[:50], RIGHT)
    assert app.unknown is None and app.completion.skill == "s"
    assert app.completion.classification.committed
    assert app.view.panel.get_title() == "recognised: s"


def test_open_set_null_completes_every_prompt_as_some_skill(make_app, alpha, letter_s):
    from p2a.datasets.demos import load_demo

    app, drv = make_app(open_set=None)
    assert app.library.open_set is None
    teach(drv, alpha, "alpha")
    drv.key("n")
    teach(drv, letter_s, "s")
    drv.stroke(load_demo("heart")[::2][:80], RIGHT)
    assert app.unknown is None and app.completion.skill in ("alpha", "s")


def test_a_session_library_loses_its_rule_with_open_set_null(make_app, alpha, tmp_path):
    app, drv = make_app(rule=True)
    teach(drv, alpha)
    drv.key("s")
    off, _ = make_app(open_set=None)
    off.load(app.cfg.session)
    assert off.library.names == ["skill1"] and off.library.open_set is None
    on, _ = make_app(rule=True)
    on.load(app.cfg.session)
    assert on.library.open_set == app.library.open_set


def test_a_smaller_prompt_commits_under_the_rule_because_of_relative_speed(make_app, alpha, moved):
    """A prompt at 0.75 x its demo's size sampled at the pen speed is off the demo's pace
    (1 / 0.75 times as many samples per length): its fit is too poor for the default rule.
    Sampled at the pen speed times its scale (``relative_speed``, on by default) it is the
    demo's pace and commits."""
    app, drv = make_app(rule=True)
    assert app.cfg.relative_speed
    teach(drv, alpha)
    drv.stroke(moved.apply(alpha[:45]), RIGHT)
    assert app.unknown is None and app.completion.skill == "skill1"
    app.cfg.relative_speed = False
    app.update_completion(final=True)
    assert app.completion is None and app.unknown.best == "skill1"


def test_bad_open_set_names_are_refused():
    from p2a.gui.config import GuiConfig

    with pytest.raises(ValueError, match=r"gui config: open_set: no bundled open-set rule named 'nope'"):
        GuiConfig.from_any({"open_set": "nope"})
