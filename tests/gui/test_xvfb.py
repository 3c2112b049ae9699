"""The real window under Xvfb: open it, draw with events, save a screenshot.

The TkAgg backend: Tk ships with Python (Debian: python3-tk) and needs nothing more than an
X server. Qt is not tested: a Qt binding is a large wheel that also needs a set of xcb
system libraries, and the GUI's code paths (blitting, the event loop, the canvas buffer) are
matplotlib's, the same under either toolkit. Where Xvfb or Tk is missing the test skips,
naming which; CI installs both and fails on any skip (tests/conftest.py).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

PROBE = textwrap.dedent(
    """
    import sys
    import matplotlib
    matplotlib.use(sys.argv[1])
    import matplotlib.pyplot as plt
    plt.figure()
    plt.pause(0.05)
    print("OPENED")
    """
)

# both drivers' canvas and mouse: an event at a board point, as the window would send it
MOUSE = textwrap.dedent(
    """
    canvas = app.fig.canvas


    def mouse(name, p, button):
        x, y = app.view.board.transData.transform(p)
        canvas.callbacks.process(name, MouseEvent(name, canvas, x, y, button=button))
    """
)

SCRIPT = textwrap.dedent(
    """
    import sys
    import matplotlib
    matplotlib.use(sys.argv[1])
    import matplotlib.pyplot as plt
    import matplotlib.image as mpimg
    import numpy as np
    from matplotlib.backend_bases import KeyEvent, MouseEvent
    from p2a.datasets.demos import load_demo
    from p2a.geometry.similarity import Similarity
    from p2a.gui import DrawingApp

    app = DrawingApp({"session": sys.argv[3], "export": sys.argv[2] + ".export.png"})
    assert app.view.interactive, type(app.fig.canvas)
    plt.show(block=False)
    plt.pause(0.2)
    # <mouse>

    def stroke(pts, button):
        mouse("button_press_event", pts[0], button)
        assert app.view._fast == canvas.supports_blit  # blitting while drawing
        for i, p in enumerate(pts[1:]):
            mouse("motion_notify_event", p, button)
            if i % 10 == 0:
                plt.pause(0.001)  # let the window's event loop run, as while drawing
        mouse("button_release_event", pts[-1], button)
        assert not app.view._fast

    def key(k):
        canvas.callbacks.process("key_press_event", KeyEvent("key_press_event", canvas, k))

    demo = load_demo("treble_clef")[::3]
    stroke(demo, 1)
    key("t")
    stroke(Similarity(0.7, -0.4, np.array([0.01, 0.0])).apply(demo[:45]), 3)
    key("b")
    plt.pause(0.3)
    assert app.completion is not None, app.message
    assert len(app.view.completion.get_xydata()) > 5
    canvas.draw()
    pixels = np.asarray(canvas.buffer_rgba())  # what the window shows
    assert pixels.shape[0] > 100 and pixels.std() > 1.0
    mpimg.imsave(sys.argv[2], pixels)
    print("OK", app.message)
    plt.close("all")
    """
).replace("# <mouse>\n", MOUSE)

# Three strokes of a four-stroke skill, the pen lifted between them: the window's own timer
# ends the drawing after gui.end_pause_s with the pen up, and the fourth stroke is completed.
STROKES = textwrap.dedent(
    """
    import sys
    import matplotlib
    matplotlib.use(sys.argv[1])
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.backend_bases import KeyEvent, MouseEvent
    from p2a.drawing import Drawing
    from p2a.geometry.similarity import Similarity
    from p2a.gui import DrawingApp

    PAUSE = 1.0                              # long enough for a loaded machine between strokes
    app = DrawingApp({"session": sys.argv[3], "end_pause_s": PAUSE, "open_set": None})
    plt.show(block=False)
    plt.pause(0.2)
    # <mouse>

    def stroke(pts, button):
        mouse("button_press_event", pts[0], button)
        for i, p in enumerate(pts[1:]):
            mouse("motion_notify_event", p, button)
            if i % 10 == 0:
                plt.pause(0.001)
        mouse("button_release_event", pts[-1], button)
        plt.pause(0.01)                      # pen up, shorter than the pause: same drawing

    t = np.linspace(0.0, np.pi, 60)
    ki = [np.c_[0.03 * np.cos(t), 0.03 * np.sin(t) + 0.02],
          np.c_[np.full(30, -0.03), np.linspace(0.02, -0.03, 30)],
          np.c_[np.linspace(-0.04, 0.04, 40), np.full(40, -0.045)],
          np.c_[np.linspace(0.01, 0.035, 20), np.linspace(0.0, -0.025, 20)]]
    for s in ki:
        stroke(s, 1)
    assert app.drawing is not None and app.drawing.n_strokes == 4, app.message
    plt.pause(2 * PAUSE)                     # the pause ends the demo; t trains it
    assert app.drawing is None and app.pending.n_strokes == 4, app.message
    canvas.callbacks.process("key_press_event", KeyEvent("key_press_event", canvas, "t"))
    assert isinstance(app.demos["skill1"], Drawing), app.message

    moved = Similarity(0.8, 0.3, np.array([0.01, -0.005]))
    for s in ki[:3]:
        stroke(moved.apply(s), 3)
        assert app.completion is not None, app.message   # live, across strokes
    assert app.drawing.n_strokes == 3
    plt.pause(2 * PAUSE)                     # no key: the pause ends the prompt
    assert app.drawing is None, app.message
    comp = app.completion
    assert comp is not None and comp.drawing.n_strokes == 3, app.message
    ink, travel = comp.pieces
    fourth, target = ink[-1], moved.apply(ki[3])
    assert len(travel) >= 1 and len(fourth) > 5, (len(ink), len(travel))
    assert np.linalg.norm(fourth[0] - target[0]) < 0.006, fourth[0]
    assert np.linalg.norm(fourth[-1] - target[-1]) < 0.006, fourth[-1]
    line = app.view.completion.get_xydata()
    assert np.isnan(line[:, 0]).any() or len(ink) == 1   # no ink across the pen-up move
    canvas.draw()
    pixels = np.asarray(canvas.buffer_rgba())
    assert pixels.std() > 1.0
    print("OK", app.message)
    plt.close("all")
    """
).replace("# <mouse>\n", MOUSE)


@pytest.fixture(scope="module")
def xvfb_display():
    exe = shutil.which("Xvfb")
    if exe is None:
        pytest.skip("Xvfb is not installed")
    r, w = os.pipe()
    proc = subprocess.Popen(
        [exe, "-displayfd", str(w), "-screen", "0", "1280x900x24", "-nolisten", "tcp"],
        pass_fds=(w,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(w)
    try:
        with os.fdopen(r) as fh:
            number = fh.readline().strip()
        if not number:
            pytest.skip("Xvfb did not start")
        yield f":{number}"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


def _drive(tmp_path, display, script_text, shot):
    """Run ``script_text`` in a TkAgg window on ``display``; returns the finished process."""
    backend = "TkAgg"
    if importlib.util.find_spec("tkinter") is None:
        pytest.skip("TkAgg: tkinter is not installed (Debian: python3-tk)")
    env = dict(os.environ, DISPLAY=display, MPLBACKEND=backend)
    env.pop("WAYLAND_DISPLAY", None)
    probe = tmp_path / "probe.py"
    probe.write_text(PROBE)
    res = subprocess.run(
        [sys.executable, str(probe), backend], env=env, capture_output=True, text=True, timeout=60
    )
    assert "OPENED" in res.stdout, f"{backend} cannot open a window: {res.stderr[-2000:]}"
    script = tmp_path / "drive.py"
    script.write_text(script_text)
    res = subprocess.run(
        [sys.executable, str(script), backend, str(shot), str(tmp_path / "s.pt")],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        cwd=Path(__file__).resolve().parents[2],
    )
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-4000:]
    assert "OK" in res.stdout
    return res


def test_real_window_under_xvfb(tmp_path, xvfb_display):
    shot = tmp_path / "gui_TkAgg.png"
    _drive(tmp_path, xvfb_display, SCRIPT, shot)
    if os.environ.get("P2A_KEEP_SCREENSHOT"):
        shutil.copy(shot, os.environ["P2A_KEEP_SCREENSHOT"])
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_three_strokes_and_a_pause_under_xvfb(tmp_path, xvfb_display):
    """A skill of four strokes taught and a prompt of three drawn in the real window, the
    pen lifted between strokes; its timer ends each drawing, and the fourth is completed."""
    _drive(tmp_path, xvfb_display, STROKES, tmp_path / "strokes.png")
