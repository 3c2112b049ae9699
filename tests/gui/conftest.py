"""Drive the drawing GUI with synthetic matplotlib events on the Agg backend."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.backend_bases import KeyEvent, MouseEvent  # noqa: E402

from p2a.datasets.demos import load_demo  # noqa: E402
from p2a.geometry.similarity import Similarity  # noqa: E402

LEFT, RIGHT = 1, 3


class Driver:
    """Mouse strokes and key presses on a DrawingApp's canvas, in board coordinates."""

    def __init__(self, app):
        self.app = app
        self.canvas = app.fig.canvas

    def _mouse(self, name, p, button):
        x, y = self.app.view.board.transData.transform(p)
        self.canvas.callbacks.process(name, MouseEvent(name, self.canvas, x, y, button=button))

    def stroke(self, pts, button=LEFT, release=True, end=True):
        """Draw ``pts`` with ``button``; ``release`` lifts the pen, ``end`` then ends the
        drawing with Enter (lifting the pen alone continues the drawing)."""
        pts = np.asarray(pts, dtype=float)
        half = self.app.cfg.board_size / 2
        assert np.all(np.abs(pts) < half), "stroke leaves the board"
        self._mouse("button_press_event", pts[0], button)
        for p in pts[1:]:
            self._mouse("motion_notify_event", p, button)
        if release:
            self._mouse("button_release_event", pts[-1], button)
            if end:
                self.key("enter")

    def strokes(self, strokes, button=LEFT, end=True):
        """Draw several strokes, the pen lifted between them, as one drawing."""
        for s in strokes:
            self.stroke(s, button, end=False)
        if end:
            self.key("enter")

    def key(self, *keys):
        for k in keys:
            self.canvas.callbacks.process("key_press_event", KeyEvent("key_press_event", self.canvas, k))

    def type(self, text):
        self.key(*text)


@pytest.fixture
def make_app(tmp_path):
    from p2a.gui import DrawingApp

    figs = []

    def make(rule=False, **cfg):
        """An app; ``rule``: keep the GUI's default open-set rule. Off otherwise: these tests
        draw prompts at 0.75 x their demo's size sampled at the pen speed, off the demo's
        pace, which the default rule refuses as no skill (test_app's open-set tests)."""
        if not rule:
            cfg.setdefault("open_set", None)
        cfg.setdefault("session", str(tmp_path / "session.pt"))
        cfg.setdefault("export", str(tmp_path / "board.png"))
        fig = plt.figure(figsize=(8, 5))
        figs.append(fig)
        app = DrawingApp(cfg, fig=fig)
        return app, Driver(app)

    yield make
    for f in figs:
        plt.close(f)


@pytest.fixture(scope="session")
def alpha():
    return load_demo("alpha")[::2]  # every other sample: fewer events, same shape


@pytest.fixture(scope="session")
def letter_s():
    return load_demo("s")[::2]


@pytest.fixture(scope="session")
def moved():
    return Similarity(0.75, 0.5, np.array([0.01, -0.01]))


@pytest.fixture(scope="session")
def ka():
    """A drawing of three strokes (m): an arch, a bar down from its right foot, a bar across
    under it; each densely sampled, as a mouse would give it."""
    t = np.linspace(0.0, np.pi, 60)
    arch = np.c_[0.03 * np.cos(t), 0.03 * np.sin(t) + 0.02]
    down = np.c_[np.full(30, -0.03), np.linspace(0.02, -0.03, 30)]
    across = np.c_[np.linspace(-0.04, 0.04, 40), np.full(40, -0.045)]
    return [arch, down, across]


class Clock:
    """A clock a test moves on by hand (the app's ``clock``)."""

    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


@pytest.fixture
def clock():
    return Clock()
