"""Pictures of a takeover: the board as a PNG (matplotlib, headless) and an optional
GIF / MP4 of the arm from TinyRenderer camera images (imageio)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from p2a.sim.physics.world import INK_COLOURS

__all__ = ["board_png", "Video"]


def board_png(path, result, title: str | None = None) -> Path:
    """Draw the board of a :class:`~p2a.sim.scenarios.registry.TakeoverResult` to ``path`` (PNG).

    Demonstration(s) in green, the intended shape dashed grey, prompt ink blue, autonomous
    ink red, the commanded continuation dotted orange, the takeover point a black cross.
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
    for i, (name, demo) in enumerate(result.demos.items()):
        ax.plot(*demo.T, color=INK_COLOURS["demo"], lw=1.2, alpha=0.5,
                label="demonstration (data)" if i == 0 else None)
        ax.annotate(name, demo[0], fontsize=8, color=INK_COLOURS["demo"])
    for j, s in enumerate(result.ink.strokes("demo")):
        ax.plot(*s.T, color=INK_COLOURS["demo"], lw=2.0, label="demonstration ink" if j == 0 else None)
    ax.plot(*result.intended.T, color="0.55", lw=1.0, ls="--", label="intended shape")
    if len(result.prediction):
        ax.plot(*result.prediction.T, color="orange", lw=1.0, ls=":", label="commanded continuation")
    for j, s in enumerate(result.ink.strokes("travel")):
        ax.plot(*s.T, color=INK_COLOURS["travel"], lw=1.0, label="other ink" if j == 0 else None)
    for phase, label in (("prompt", "prompt ink (operator)"), ("auto", "autonomous ink (robot)")):
        for j, s in enumerate(result.ink.strokes(phase)):
            ax.plot(*s.T, color=INK_COLOURS[phase], lw=1.8, label=label if j == 0 else None)
    if result.takeover_at is not None:
        ax.plot(*result.takeover_at, "kx", ms=8, mew=2, label="takeover")
    m = result.metrics
    if title is None:
        def f(k, fmt="{:.2f}"):
            v = m.get(k)
            return "n/a" if v is None else fmt.format(v)
        reason = str(m.get("reason", ""))
        reason = reason if len(reason) <= 110 else reason[:107] + "..."
        title = (f"{m.get('scenario', '')}: {m.get('outcome', '')} — {reason}\nink error "
                 f"{f('ink_error_mm')} mm, coverage {f('ink_coverage')}, tracking "
                 f"{f('tracking_rms_mm')} mm RMS, takeover {f('takeover_latency_ms', '{:.0f}')} ms")
        if m.get("skill"):
            probs = ", ".join(f"{k} {v:.2f}" for k, v in m["probabilities_at_commit"].items())
            title += f"\nskill: {m['skill']} ({probs})"
    ax.set_title(title, fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(-w / 2 - 0.01, w / 2 + 0.01)
    ax.set_ylim(-d / 2 - 0.01, d / 2 + 0.01)
    ax.set_xlabel("u (m)")
    ax.set_ylabel("v (m)")
    ax.legend(fontsize=7, loc="lower left", ncol=2)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def spatial_png(path, result) -> Path:
    """Draw a spatial takeover (:func:`~p2a.sim.scenarios.spatial.run_spatial`) in 3-D to ``path``
    (PNG): the board's drawable area at h = 0, the learned demonstration green, the intended
    copy dashed grey, the measured prompt blue, the commanded continuation dotted orange, the
    pen's autonomous trace red."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(8, 6), dpi=120)
    ax = fig.add_subplot(projection="3d")
    hu, hv = result.board.half
    ax.plot([-hu, hu, hu, -hu, -hu], [-hv, -hv, hv, hv, -hv], [0] * 5, color="0.6", lw=0.8,
            label="board (drawable area)")
    demo = result.demos.get("learned", result.demos["demo"])
    ax.plot(*demo.T, color=INK_COLOURS["demo"], lw=1.4, label="demonstration (learned)")
    ax.plot(*result.intended.T, color="0.55", lw=1.0, ls="--", label="intended copy")
    if len(result.prompt):
        ax.plot(*result.prompt.T, color=INK_COLOURS["prompt"], lw=2.0, label="prompt (operator)")
    if len(result.prediction):
        ax.plot(*result.prediction.T, color="orange", lw=1.0, ls=":", label="commanded continuation")
    trace = result.extra.get("trace", np.zeros((0, 3)))
    if len(trace):
        ax.plot(*trace.T, color=INK_COLOURS["auto"], lw=1.8, label="autonomous trace (robot)")
    m = result.metrics

    def f(k, fmt="{:.2f}"):
        return "n/a" if m.get(k) is None else fmt.format(m[k])

    reason = str(m.get("reason", ""))
    reason = reason if len(reason) <= 100 else reason[:97] + "..."
    ax.set_title(f"spatial: {m.get('outcome', '')} — {reason}\npath error {f('path_error_mm')} mm, "
                 f"coverage {f('path_coverage')}, tracking {f('tracking_rms_mm')} mm RMS, "
                 f"takeover {f('takeover_latency_ms', '{:.0f}')} ms", fontsize=8)
    ax.set_xlabel("u (m)")
    ax.set_ylabel("v (m)")
    ax.set_zlabel("h (m)")
    ax.set_box_aspect((2 * hu, 2 * hv, max(0.2, 2 * hv / 2)))
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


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
