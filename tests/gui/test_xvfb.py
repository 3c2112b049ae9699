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
    canvas = app.fig.canvas

    def mouse(name, p, button):
        x, y = app.view.board.transData.transform(p)
        canvas.callbacks.process(name, MouseEvent(name, canvas, x, y, button=button))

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
)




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


def test_real_window_under_xvfb(tmp_path, xvfb_display):
    backend = "TkAgg"
    if importlib.util.find_spec("tkinter") is None:
        pytest.skip("TkAgg: tkinter is not installed (Debian: python3-tk)")
    shot = tmp_path / f"gui_{backend}.png"
    env = dict(os.environ, DISPLAY=xvfb_display, MPLBACKEND=backend)
    env.pop("WAYLAND_DISPLAY", None)
    probe = tmp_path / "probe.py"
    probe.write_text(PROBE)
    res = subprocess.run(
        [sys.executable, str(probe), backend], env=env, capture_output=True, text=True, timeout=60
    )
    assert "OPENED" in res.stdout, f"{backend} cannot open a window: {res.stderr[-2000:]}"
    script = tmp_path / "drive.py"
    script.write_text(SCRIPT)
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
    if os.environ.get("P2A_KEEP_SCREENSHOT"):
        shutil.copy(shot, os.environ["P2A_KEEP_SCREENSHOT"])
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
