"""The takeover pictures, from small synthetic results (no simulator): the legend lists only
what a reader can see, and the 3-D view is zoomed to the curves, not the whiteboard.

Visibility is judged on the image itself: a legend entry is visible when hiding the series
it names changes the pixels inside its axes."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from p2a.sim.physics import render  # noqa: E402
from p2a.sim.physics.whiteboard import Whiteboard  # noqa: E402
from p2a.sim.takeover.report import TakeoverResult  # noqa: E402

MARGIN = 0.1     # the padding spatial_png promises: a tenth of the curves' largest side


class FakeInk:
    def __init__(self, **strokes):
        self._strokes = strokes

    def strokes(self, phase):
        return [np.asarray(s, float) for s in self._strokes.get(phase, [])]


def _clef(n=300):
    t = np.linspace(0, 1, n)
    r = 0.02 + 0.03 * t
    return np.c_[r * np.cos(6 * np.pi * t), r * np.sin(6 * np.pi * t) + 0.05 * t]


def _board_result(completed: bool) -> TakeoverResult:
    demo = _clef() + [-0.13, 0.0]
    intended = _clef() + [0.13, 0.0]
    cut = 120
    prompt, auto = intended[:cut + 1], intended[cut:]
    if completed:      # demonstration inked over its data, a blot where the prompt began
        ink = FakeInk(demo=[demo], travel=[prompt[:1]], prompt=[prompt], auto=[auto])
        prediction = auto
    else:              # held before the takeover: no ink of the robot, nothing commanded
        ink = FakeInk(prompt=[prompt])
        prediction = np.zeros((0, 2))
    m = dict(scenario="passive", outcome="completed" if completed else "held", reason="test")
    return TakeoverResult(m, Whiteboard(), ink, {"demo": demo}, intended, prompt, prediction,
                          prompt[-1] if completed else None)


def _spatial_result() -> TakeoverResult:
    t = np.linspace(0, 2 * np.pi, 200)
    loop = np.c_[0.03 * np.sin(t), 0.04 * np.sin(2 * t), 0.03 * np.cos(t)]
    demo = loop + [-0.12, 0.0, 0.1]
    intended = 0.8 * loop + [0.12, 0.02, 0.09]
    prompt, prediction = intended[:81], intended[80:]
    m = dict(scenario="spatial", outcome="completed", reason="test")
    return TakeoverResult(m, Whiteboard(), FakeInk(), {"demo": demo, "learned": demo}, intended,
                          prompt, prediction, prompt[-1], extra={"trace": prediction.copy()})


@pytest.fixture
def drawn(monkeypatch, tmp_path):
    """Draw with a render function and keep the figure open: returns it."""
    close = plt.close
    monkeypatch.setattr(plt, "close", lambda *a, **k: None)

    def draw(function, result):
        before = set(plt.get_fignums())
        function(tmp_path / "picture.png", result)
        (num,) = set(plt.get_fignums()) - before
        return plt.figure(num)

    yield draw
    close("all")


def _pixels(fig, ax):
    fig.canvas.draw()
    x0, y0, x1, y1 = np.round(ax.bbox.extents).astype(int)
    img = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].astype(int)
    h = img.shape[0]
    return img[h - y1:h - y0, x0:x1]


def invisible_entries(fig) -> list[str]:
    """The legend labels of ``fig`` whose series do not change the picture when hidden."""
    bad = []
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        legend.set_visible(False)
        full = _pixels(fig, ax)
        for text in legend.get_texts():
            label = text.get_text()
            named = [a for a in ax.get_children() if a.get_label() == label]
            for a in named:
                a.set_visible(False)
            changed = (np.abs(_pixels(fig, ax) - full).max(axis=2) > 60).sum()
            for a in named:
                a.set_visible(True)
            if changed < 4:
                bad.append(label)
        legend.set_visible(True)
    return bad


def _labels(fig):
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]


def test_the_visibility_check_sees_a_hidden_and_an_empty_series():
    fig, ax = plt.subplots(dpi=120)
    x = np.linspace(0, 1, 50)
    ax.plot(x, x, lw=1.0, label="under")
    ax.plot(x, x, lw=2.0, label="over")
    ax.plot(x, 1 - x, lw=1.0, ls="--", label="apart")
    ax.plot([], [], label="empty")
    ax.plot([0.5], [0.9], label="one point, no marker")
    ax.legend()
    try:
        assert invisible_entries(fig) == ["under", "empty", "one point, no marker"]
    finally:
        plt.close(fig)


@pytest.mark.parametrize("completed", [True, False])
def test_the_board_legend_lists_only_what_can_be_seen(drawn, completed):
    fig = drawn(render.board_png, _board_result(completed))
    assert invisible_entries(fig) == []
    labels = _labels(fig)
    # the references a reader compares the ink with are drawn on top, so they are listed
    assert {"prompt ink (operator)", "intended shape"} <= set(labels)
    if completed:
        assert {"autonomous ink (robot)", "commanded continuation", "takeover",
                "demonstration ink"} <= set(labels)
    else:
        assert "demonstration (data)" in labels and "commanded continuation" not in labels
        assert "autonomous ink (robot)" not in labels and "other ink" not in labels


def _curves_of(ax, curves):
    """The named curves drawn (as 3-D lines) in ``ax``."""
    shown = {}
    for line in ax.get_lines():
        xyz = np.column_stack(line.get_data_3d())
        for name, c in curves.items():
            if c.shape == xyz.shape and np.allclose(c, xyz):
                shown[name] = c
    return shown


def test_the_spatial_view_is_zoomed_to_its_curves_not_the_board(drawn):
    r = _spatial_result()
    curves = dict(demo=r.demos["learned"], prompt=r.prompt, prediction=r.prediction,
                  trace=r.extra["trace"], intended=r.intended)
    fig = drawn(render.spatial_png, r)
    assert invisible_entries(fig) == []
    seen = set()
    for ax in fig.axes:
        shown = _curves_of(ax, curves)
        if not shown:
            continue
        seen |= set(shown)
        pts = np.concatenate(list(shown.values()))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = MARGIN * (hi - lo).max() + 1e-3
        limits = np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()])
        assert np.all(limits[:, 0] <= lo) and np.all(limits[:, 1] >= hi), "curves cut off"
        assert np.all(limits[:, 1] <= hi + pad), (limits, hi)
        # u and v within the margin; h may reach down to the board (h = 0) below the curves
        assert np.all(limits[:2, 0] >= lo[:2] - pad), (limits, lo)
        assert limits[2, 0] >= lo[2] - pad or limits[2, 0] == pytest.approx(0.0)
        # the board is context only: nothing drawn reaches outside the view
        for line in ax.get_lines():
            xyz = np.column_stack(line.get_data_3d())
            assert np.all(xyz >= limits[:, 0] - 1e-9) and np.all(xyz <= limits[:, 1] + 1e-9)
    assert seen == set(curves)
    # the takeover's curves share one view
    assert any({"prompt", "prediction", "trace", "intended"} <= set(_curves_of(ax, curves))
               for ax in fig.axes)


def test_a_long_reason_is_wrapped_whole_into_the_board_title():
    """A held run's reason is long; the title keeps all of it, wrapped to the figure's width."""
    reason = ("held before the end: the gate stopped the arm where the tube's 95 % half-width "
              "reached 33 % of the skill's size (limit 25 %), 41 of 120 predicted samples drawn")
    title = render._board_title({"scenario": "passive", "outcome": "held", "reason": reason})
    lines = title.splitlines()
    assert max(len(line) for line in lines) <= render.TITLE_WIDTH
    assert " ".join(lines).count("41 of 120 predicted samples drawn") == 1 and "..." not in title
