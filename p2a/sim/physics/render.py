"""Pictures of a takeover: the board as a PNG (matplotlib, headless) and an optional
GIF / MP4 of the arm from TinyRenderer camera images (imageio)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from p2a.sim.physics.world import INK_COLOURS

__all__ = ["board_png", "spatial_png", "visible_legend", "hidden", "zoom_3d", "Video"]


# Drawing order: the board, then ink (thick, solid), then the thin references a reader
# compares the ink with (intended shape, commanded continuation) on top, then the takeover.
_INK, _INTENDED, _COMMANDED, _MARK = 2, 4, 5, 6


def board_png(path, result, title: str | None = None) -> Path:
    """Draw the board of a :class:`~p2a.sim.scenarios.registry.TakeoverResult` to ``path`` (PNG).

    Demonstration(s) in green, prompt ink blue, autonomous ink red, other ink grey; on top of
    the ink, thin, the intended shape dashed dark grey and the commanded continuation dotted
    orange; the takeover point a black cross. The legend lists only what can be seen
    (:func:`visible_legend`): no empty series, nothing hidden under the ink.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    board = result.board
    fig, ax = plt.subplots(figsize=(8, 5.6), dpi=120)
    w, d = board.size
    ax.add_patch(plt.Rectangle((-w / 2, -d / 2), w, d, fc=(0.97, 0.97, 0.94), ec="0.4"))
    hu, hv = board.half
    ax.add_patch(plt.Rectangle((-hu, -hv), 2 * hu, 2 * hv, fc="none", ec="0.75", ls=":"))
    for name, demo in result.demos.items():
        strokes = getattr(demo, "strokes", [demo])      # a drawing: each stroke apart
        for s in strokes:
            ax.plot(*s.T, color=INK_COLOURS["demo"], lw=1.2, alpha=0.5,
                    label="demonstration (data)")
        ax.annotate(name, strokes[0][0], fontsize=8, color=INK_COLOURS["demo"])
    # stray ink first: a blot under a stroke is hidden (and unlisted), one beside it shows
    for phase, label, lw in (("travel", "other ink", 1.0), ("demo", "demonstration ink", 2.0),
                             ("prompt", "prompt ink (operator)", 2.2),
                             ("auto", "autonomous ink (robot)", 2.2),
                             ("lift", "stray ink (robot's pen should be up)", 2.2)):
        for s in result.ink.strokes(phase):
            if phase == "lift" and len(s) == 1:   # where the pen leaves or meets the board
                continue
            ax.plot(*s.T, color=INK_COLOURS[phase], lw=lw, label=label, zorder=_INK,
                    **({"marker": "o", "ms": 1.5} if len(s) == 1 else {}))
    _references(ax, _strokes_apart(result), result.prediction)
    travel = result.extra.get("travel")
    if travel is not None and len(travel):
        ax.plot(*np.asarray(travel).T, color="0.45", lw=0.9, ls=(0, (6, 2, 1, 2)),
                label="pen-up travel (commanded, in the air)", zorder=_COMMANDED)
    if result.takeover_at is not None:
        ax.plot(*result.takeover_at, "kx", ms=8, mew=2, label="takeover", zorder=_MARK)
    ax.set_title(_board_title(result.metrics) if title is None else title, fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(-w / 2 - 0.01, w / 2 + 0.01)
    ax.set_ylim(-d / 2 - 0.01, d / 2 + 0.01)
    ax.set_xlabel("u (m)")
    ax.set_ylabel("v (m)")
    visible_legend(ax, fontsize=7, loc="lower left", ncol=2)
    return _save(fig, path)


def _strokes_apart(result) -> np.ndarray:
    """The intended shape's samples; a drawing's strokes apart (NaN rows between them)."""
    drawing = result.extra.get("intended_drawing")
    if drawing is None:
        return result.intended
    gap = np.full((1, drawing.dim), np.nan)
    return np.concatenate([x for s in drawing.strokes for x in (s, gap)][:-1])


def _references(ax, intended, prediction, copy: str = "intended shape") -> None:
    """The intended shape and the commanded continuation, thin and on top of the ink (they
    mostly coincide with it), each in its own dash so both show where they overlap."""
    if len(intended):
        ax.plot(*np.asarray(intended).T, color="0.2", lw=0.8, ls=(0, (5, 3)), label=copy,
                zorder=_INTENDED)
    if len(prediction):
        ax.plot(*np.asarray(prediction).T, color="orange", lw=1.3, ls=(0, (1, 2)),
                label="commanded continuation", zorder=_COMMANDED)


#: characters per line of a board's title (what fits its width at the title's font size)
TITLE_WIDTH = 100


def _board_title(m: dict) -> str:
    def f(k, fmt="{:.2f}"):
        v = m.get(k)
        return "n/a" if v is None else fmt.format(v)

    import textwrap

    # wrapped, whole: a held run's reason is what a reader needs, and one long line runs off
    # the figure
    head = textwrap.fill(f"{m.get('scenario', '')}: {m.get('outcome', '')} — {m.get('reason', '')}",
                         TITLE_WIDTH)
    title = (f"{head}\nink error "
             f"{f('ink_error_mm')} mm, coverage {f('ink_coverage')}, tracking "
             f"{f('tracking_rms_mm')} mm RMS, takeover {f('takeover_latency_ms', '{:.0f}')} ms")
    if m.get("skill"):
        probs = ", ".join(f"{k} {v:.2f}" for k, v in m["probabilities_at_commit"].items())
        title += f"\nskill: {m['skill']} ({probs})"
    return title


def _save(fig, path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def visible_legend(ax, **kwargs):
    """``ax.legend(**kwargs)`` of the labelled series a reader can see: one entry per label,
    kept if at least one of its lines has a drawn point in view that no line drawn over it
    hides (:func:`hidden`). Empty series and series under the ink get no entry."""
    ax.figure.canvas.draw()            # final transforms; 3-D lines get their 2-D projection
    lines = sorted(ax.get_lines(), key=lambda a: a.get_zorder())   # stable: drawing order
    entries: dict = {}
    for i, line in enumerate(lines):
        label = line.get_label()
        if label.startswith("_") or label in entries:
            continue
        group = [j for j in range(i, len(lines)) if lines[j].get_label() == label]
        if any((~hidden(lines[j], lines[j + 1:])).any() for j in group):
            entries[label] = line
    others = [a for a in ax.collections if not a.get_label().startswith("_")]
    handles = list(entries.values()) + others
    return ax.legend(handles, [h.get_label() for h in handles], **kwargs)


def hidden(line, over) -> np.ndarray:
    """Per drawn point of ``line`` (display pixels, after a draw): True where it cannot be
    seen: outside the axes, or inside the stroke of a solid opaque line in ``over`` (lines
    drawn after it) at least as wide. A line of fewer than two points without a marker draws
    nothing: all hidden (an empty result for an empty line)."""
    from p2a.sim.physics.whiteboard import distance_to_polyline

    px = line.get_transform().transform(np.asarray(line.get_xydata(), float).reshape(-1, 2))
    px = px[np.isfinite(px).all(axis=1)]
    marker = line.get_marker() not in (None, "", "None", " ", "none")
    width = line.get_markersize() if marker and line.get_linestyle() == "None" else line.get_linewidth()
    if len(px) < 2 and not marker:
        return np.ones(len(px), bool)
    to_px = line.figure.dpi / 72.0
    box = line.axes.bbox
    out = ~((px[:, 0] >= box.x0) & (px[:, 0] <= box.x1) & (px[:, 1] >= box.y0) & (px[:, 1] <= box.y1))
    for top in over:
        a = top.get_alpha()
        if top.get_linestyle() != "-" or (a is not None and a < 0.99) or not top.get_visible():
            continue
        tp = top.get_transform().transform(np.asarray(top.get_xydata(), float).reshape(-1, 2))
        tp = tp[np.isfinite(tp).all(axis=1)]
        allow = (top.get_linewidth() - width) / 2 * to_px + 0.5
        if len(tp) >= 2 and allow >= 0 and not out.all():
            out[~out] = distance_to_polyline(px[~out], tp) <= allow
    return out


def spatial_png(path, result, margin: float = 0.1) -> Path:
    """Draw a spatial takeover (:func:`~p2a.sim.scenarios.spatial.run_spatial`) in 3-D to ``path``
    (PNG), two views each zoomed to its curves (:func:`zoom_3d`): the learned demonstration
    green; the takeover: measured prompt blue, the pen's autonomous trace red, on top, thin,
    the intended copy dashed dark grey and the commanded continuation dotted orange, the
    takeover a black cross. The board (h = 0) shows only where it lies within a view."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(11, 5.6), dpi=120)
    grid = fig.add_gridspec(1, 2, width_ratios=(1, 1.45))
    ax_demo = fig.add_subplot(grid[0], projection="3d", computed_zorder=False)
    ax = fig.add_subplot(grid[1], projection="3d", computed_zorder=False)
    half = result.board.half
    demo = result.demos.get("learned", result.demos["demo"])
    ax_demo.plot(*demo.T, color=INK_COLOURS["demo"], lw=1.6, label="demonstration (learned)",
                 zorder=_INK)
    zoom_3d(ax_demo, [demo], half, margin)
    ax_demo.set_title("demonstration", fontsize=9)
    trace = result.extra.get("trace", np.zeros((0, 3)))
    for curve, colour, label in ((result.prompt, INK_COLOURS["prompt"], "prompt (operator)"),
                                 (trace, INK_COLOURS["auto"], "autonomous trace (robot)")):
        if len(curve):
            ax.plot(*curve.T, color=colour, lw=2.2, label=label, zorder=_INK)
    _references(ax, result.intended, result.prediction, copy="intended copy")
    if result.takeover_at is not None and len(result.takeover_at) == 3:
        ax.plot(*np.asarray(result.takeover_at)[:, None], "kx", ms=7, mew=2, label="takeover",
                zorder=_MARK)
    zoom_3d(ax, [result.prompt, result.prediction, trace, result.intended], half, margin)
    ax.set_title("takeover", fontsize=9)
    fig.suptitle(_spatial_title(result.metrics), fontsize=8)
    for a in (ax_demo, ax):
        visible_legend(a, fontsize=7, loc="upper left")
    return _save(fig, path)


def _spatial_title(m: dict) -> str:
    def f(k, fmt="{:.2f}"):
        return "n/a" if m.get(k) is None else fmt.format(m[k])

    reason = str(m.get("reason", ""))
    reason = reason if len(reason) <= 100 else reason[:97] + "..."
    return (f"spatial: {m.get('outcome', '')} — {reason}\npath error {f('path_error_mm')} mm, "
            f"coverage {f('path_coverage')}, tracking {f('tracking_rms_mm')} mm RMS, "
            f"takeover {f('takeover_latency_ms', '{:.0f}')} ms")


def zoom_3d(ax, curves, half, margin: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """Limit the 3-D ``ax`` to the curves' (each (n, 3), u v h) extent, padded by ``margin``
    of its largest side (at least 5 mm), at equal scale; the view reaches down to the board
    (h = 0) when the curves are no higher above it than twice that side, and the board's
    drawable area (``half``: its half-sizes) is drawn only within the view. Returns the
    limits (lo, hi)."""
    from matplotlib.ticker import MaxNLocator

    pts = np.concatenate([np.asarray(c, float).reshape(-1, 3) for c in curves])
    pts = pts[np.isfinite(pts).all(axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    side = float((hi - lo).max())
    pad = max(margin * side, 0.005)
    lo, hi = lo - pad, hi + pad
    if lo[2] <= 2 * side + pad:
        lo[2] = min(lo[2], 0.0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(hi - lo))
    ax.set_xlabel("u (m)", fontsize=8)
    ax.set_ylabel("v (m)", fontsize=8)
    ax.set_zlabel("h above the board (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    if lo[2] <= 0.0 <= hi[2]:
        _board_within(ax, np.asarray(half, float), lo, hi)
    return lo, hi


def _board_within(ax, half, lo, hi) -> None:
    """The part of the board's drawable area (h = 0) inside the view: a light fill and the
    pieces of its edge that lie in view."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    u0, v0 = np.maximum(lo[:2], -half)
    u1, v1 = np.minimum(hi[:2], half)
    if u0 >= u1 or v0 >= v1:
        return
    ax.add_collection3d(Poly3DCollection([[(u0, v0, 0), (u1, v0, 0), (u1, v1, 0), (u0, v1, 0)]],
                                         facecolor=(0.9, 0.9, 0.85, 0.5), edgecolor="none",
                                         label="board (h = 0)", zorder=1))
    for fixed, k in ((-half[0], 0), (half[0], 0), (-half[1], 1), (half[1], 1)):
        if lo[k] <= fixed <= hi[k]:
            a, b = (v0, v1) if k == 0 else (u0, u1)
            seg = [[fixed, fixed], [a, b]] if k == 0 else [[a, b], [fixed, fixed]]
            ax.plot(*seg, [0, 0], color="0.5", lw=0.8, zorder=1)


class Video:
    """Collects camera frames of the world every ``every`` seconds (use as a frame hook).

    The TinyRenderer does not draw debug lines, so the ink is projected into each frame.

    Example:
        >>> from p2a.sim.physics.world import World, WorldConfig
        >>> vid = Video(every=0.1, size=(160, 120))
        >>> w = World(WorldConfig(), frame_hook=vid)
        >>> w.place([0.0, 0.0]); len(vid.frames) > 0
        True
        >>> w.close()
    """

    def __init__(self, every: float = 0.1, size=(320, 240), distance: float = 1.25,
                 yaw: float = 55.0, pitch: float = -32.0, target_height: float = 0.18) -> None:
        self.every = float(every)
        self.size = tuple(int(s) for s in size)
        self.distance, self.yaw, self.pitch = float(distance), float(yaw), float(pitch)
        self.target_height = float(target_height)
        self.frames: list[np.ndarray] = []
        self._next = 0.0

    def __call__(self, world) -> None:
        if world.t + 1e-9 < self._next:
            return
        self._next = world.t + self.every
        world.robot.update_pen_visual()
        target = world.board.centre + world.board.R[:, 2] * self.target_height
        rgb, V, P = world.sim.camera_image(target, self.distance, self.yaw, self.pitch,
                                           *self.size)
        for phase in ("demo", "prompt", "auto"):
            pts = world.ink.points(phase)
            if len(pts):
                self._dots(rgb, world.board.to_world(pts), V, P, INK_COLOURS[phase])
        self.frames.append(rgb)

    def _dots(self, rgb, pts, V, P, colour):
        H, W = rgb.shape[:2]
        X = np.column_stack([pts, np.ones(len(pts))]) @ (P @ V).T
        ok = X[:, 3] > 1e-9
        x = X[ok, :2] / X[ok, 3:4]
        col = np.round((x[:, 0] + 1) / 2 * (W - 1)).astype(int)
        row = np.round((1 - x[:, 1]) / 2 * (H - 1)).astype(int)
        inside = (col >= 0) & (col < W) & (row >= 0) & (row < H)
        rgb[row[inside], col[inside]] = (np.array(colour) * 255).astype(np.uint8)

    def save(self, path, fps: float | None = None) -> Path:
        """Write the frames (GIF, or MP4 if imageio's ffmpeg plugin is installed)."""
        import imageio.v2 as imageio

        if not self.frames:
            raise ValueError("no frames were captured")
        fps = fps or 1.0 / self.every
        path = Path(path)
        if path.suffix.lower() == ".gif":
            imageio.mimsave(path, self.frames, duration=1.0 / fps, loop=0)
        else:
            imageio.mimsave(path, self.frames, fps=fps)
        return path
