"""The figure of the drawing GUI: board, library panel, info box, status line, help.

Only matplotlib artists here; :class:`~p2a.gui.app.DrawingApp` decides what they show.
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, PathPatch, Polygon
from matplotlib.path import Path

from p2a.gui.stroke import nan_joined

HELP = """\
left mouse    draw a demonstration of the current skill
pen up        the next press adds a stroke; a pause or Enter ends the drawing
t             train it (a trained skill: add it as a rendition)
T             make it the skill's only rendition   n   start another skill
m             rename the current skill (type, Enter = ok, Esc = cancel)
click a bar   select that skill in the library panel
right mouse   draw a prompt: GeoGP completes it live
b             Cartesian GP baseline overlay   r   Procrustes replay overlay
a             alignment found (checkpoints, heading, scale)
s / l         save / load the session        e   export the figure as PNG
c             clear everything                u   undo the last clear / load
h             show / hide these keys"""


def band_polygon(path: np.ndarray, sigma: np.ndarray, k: float = 1.0) -> np.ndarray:
    """Outline ``(2H, 2)`` of a tube of half-width k·σ around ``path`` ``(H, 2)`` (σ ``(H,)``,
    per point; the GUI passes the calibrated 95 % half-widths, k = 1)."""
    path = np.asarray(path, dtype=np.float64)
    if len(path) < 2:
        return np.zeros((0, 2))
    tangent = np.gradient(path, axis=0)
    norm = np.linalg.norm(tangent, axis=1, keepdims=True)
    tangent = np.divide(tangent, norm, out=np.zeros_like(tangent), where=norm > 0)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    off = normal * (k * np.asarray(sigma, dtype=np.float64))[:, None]
    return np.vstack([path + off, (path - off)[::-1]])


def bands_path(paths, sigmas) -> Path:
    """One compound path of the tubes (:func:`band_polygon`) around several pieces of ink.

    >>> line = np.c_[np.linspace(0, 1, 5), np.zeros(5)]
    >>> len(bands_path([line, line + 1], [np.ones(5), np.ones(5)]).vertices)
    22
    """
    verts, codes = [], []
    for path, sigma in zip(paths, sigmas, strict=True):
        poly = band_polygon(path, sigma)
        if len(poly) < 3:
            continue
        verts += [poly, poly[:1]]
        codes += [Path.MOVETO] + [Path.LINETO] * (len(poly) - 1) + [Path.CLOSEPOLY]
    if not verts:
        return Path(np.zeros((1, 2)))
    return Path(np.vstack(verts), codes)


def first_point(demo) -> np.ndarray:
    """A demonstration's first sample (an array or a Drawing)."""
    strokes = getattr(demo, "strokes", None)
    return np.asarray(strokes[0][0] if strokes is not None else np.asarray(demo)[0])


def skill_text(name: str, renditions: int = 1) -> str:
    """A skill's label: its name, with "×K" when it has K > 1 renditions (``s ×3``)."""
    return name if renditions <= 1 else f"{name} ×{renditions}"


class BoardView:
    """All artists of the GUI figure. ``fig`` may be given (tests, embedding) or is made."""

    def __init__(self, cfg, fig=None):
        import matplotlib.pyplot as plt

        self.cfg = cfg
        self.fig = fig if fig is not None else plt.figure(figsize=cfg.figsize)
        self.fig.clear()
        self.fig.set_facecolor("white")
        manager = getattr(self.fig.canvas, "manager", None)
        if manager is not None:   # a window's title, not "Figure 1"
            manager.set_window_title("p2a: draw, teach and complete skills")
        ax = self._make_axes()
        self._make_artists(ax)
        self._fast, self._bg = False, None
        self.fig.canvas.mpl_connect("draw_event", self._on_draw)
        self._make_legend(ax)

    def _make_axes(self):
        """The board, the probability panel, the info box, the status line and the help text;
        returns the board."""
        cfg, col = self.cfg, self.cfg.colours
        half = cfg.board_size / 2
        ax = self.board = self.fig.add_axes([0.04, 0.09, 0.58, 0.83])
        ax.set_xlim(-half, half)
        ax.set_ylim(-half, half)
        ax.set_aspect("equal")
        ax.set_facecolor(col["background"])
        ax.set_title("p2a: draw a demo (left mouse), t to train; prompt with the right mouse\n"
                     f"lift the pen between strokes; a {cfg.end_pause_s:g} s pause or Enter "
                     "ends a drawing", fontsize=9.5)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(True, lw=0.3, alpha=0.5)

        self.panel = self.fig.add_axes([0.72, 0.47, 0.25, 0.46])
        self.panel.set_xlim(0, 1)
        self.panel.set_xlabel("probability")
        self.panel.set_title("skill library", fontsize=10)
        self.info_ax = self.fig.add_axes([0.66, 0.09, 0.33, 0.3])
        self.info_ax.set_axis_off()
        self.info = self.info_ax.text(0, 1, "", va="top", family="monospace", fontsize=8.5)
        self.status = self.fig.text(0.01, 0.012, "", fontsize=9, family="monospace")
        self.help = ax.text(
            0.02,
            0.98,
            HELP,
            transform=ax.transAxes,
            va="top",
            family="monospace",
            fontsize=7.5,
            bbox=dict(boxstyle="round", fc="white", ec="0.6", alpha=0.93),
            visible=False,
            zorder=10,
        )
        return ax

    def _make_artists(self, ax) -> None:
        """The board's lines, band, markers and labels (empty until there is something)."""
        col = self.cfg.colours

        def line(**kw):
            (ln,) = ax.plot([], [], **kw)
            return ln

        self.skill_lines: dict[str, object] = {}
        self.skill_labels: dict[str, object] = {}
        self.rendition_lines: dict[str, list] = {}   # renditions 2..K of each skill
        self.pending = line(color=col["demo"], lw=2.2, solid_capstyle="round", zorder=4)
        self.prompt = line(color=col["prompt"], lw=2.6, solid_capstyle="round", zorder=6)
        self.completion = line(color=col["completion"], lw=2.0, ls="--", zorder=5)
        self.band = Polygon(np.zeros((0, 2)), closed=True, fc=col["band"], ec="none", alpha=0.18, zorder=3)
        ax.add_patch(self.band)
        self.bands = PathPatch(Path(np.zeros((1, 2))), fc=col["band"], ec="none", alpha=0.18, zorder=3)
        ax.add_patch(self.bands)   # the tubes of a completion's further strokes
        self.travel = line(color=col["completion"], lw=1.0, ls=(0, (1, 3)), alpha=0.6, zorder=5)
        self.stop = line(color=col["stop"], marker="X", ms=10, ls="none", zorder=7)
        self.baseline = line(color=col["baseline"], lw=1.6, ls=":", zorder=5)
        self.replay = line(color=col["replay"], lw=1.6, ls="-.", zorder=5)
        self.aligned_demo = line(color=col["alignment"], lw=1.0, ls=(0, (1, 2)), zorder=3)
        self.checkpoints = line(color=col["alignment"], marker="o", mfc="none", ms=7, ls="none", zorder=7)
        self.partners = line(color=col["alignment"], marker="+", ms=9, ls="none", zorder=7)
        self.heading = ax.annotate(
            "",
            (0, 0),
            (0, 0),
            visible=False,
            zorder=8,
            arrowprops=dict(arrowstyle="->", color=col["alignment"], lw=1.8),
        )
        self.skill_label = ax.text(
            0.98,
            0.02,
            "",
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=12,
            weight="bold",
            zorder=9,
        )
        self.dynamic = [self.pending, self.prompt, self.completion, self.band, self.bands,
                        self.travel, self.stop, self.skill_label]

    def _make_legend(self, ax) -> None:
        col = self.cfg.colours
        handles = [
            Line2D([], [], color=col["demo"], lw=2, label="demo"),
            Line2D([], [], color=col["prompt"], lw=2.4, label="prompt"),
            Line2D([], [], color=col["completion"], lw=2, ls="--", label="GeoGP"),
            Patch(fc=col["band"], alpha=0.25, label="95 % tube"),
            Line2D([], [], color=col["completion"], lw=1, ls=(0, (1, 3)), label="pen up"),
            Line2D([], [], color=col["stop"], marker="X", ls="none", label="stop"),
            Line2D([], [], color=col["baseline"], ls=":", lw=1.6, label="Cartesian GP (b)"),
            Line2D([], [], color=col["replay"], ls="-.", lw=1.6, label="replay (r)"),
            Line2D([], [], color=col["alignment"], ls=(0, (1, 2)), label="alignment (a)"),
        ]
        ax.legend(handles=handles, loc="lower left", fontsize=7, ncols=2, framealpha=0.85)

    # ------------------------------------------------------------------ content
    def skill_colour(self, i: int) -> str:
        skills = self.cfg.colours["skills"]
        return skills[i % len(skills)]

    def set_skills(self, demos: dict, order: list[str], renditions: dict | None = None) -> None:
        """Draw the trained skills' demonstrations (thin, coloured, named at their start);
        ``renditions``: name -> its further renditions (drawn thinner), named "name ×K"."""
        renditions = renditions or {}
        for name in list(self.skill_lines):
            if name not in demos:
                self.skill_lines.pop(name).remove()
                self.skill_labels.pop(name).remove()
        for name in list(self.rendition_lines):
            for ln in self.rendition_lines.pop(name):
                ln.remove()
        for i, name in enumerate(order):
            if name not in demos:
                continue
            d = nan_joined(demos[name])
            c = self.skill_colour(i)
            if name not in self.skill_lines:
                (self.skill_lines[name],) = self.board.plot([], [], lw=1.2, alpha=0.55, zorder=2)
                self.skill_labels[name] = self.board.text(0, 0, "", fontsize=8, zorder=2)
            ln, lab = self.skill_lines[name], self.skill_labels[name]
            ln.set_data(d[:, 0], d[:, 1])
            ln.set_color(c)
            more = [nan_joined(r) for r in renditions.get(name, [])]
            self.rendition_lines[name] = [self.board.plot(r[:, 0], r[:, 1], lw=0.8, alpha=0.4,
                                                          color=c, zorder=2)[0] for r in more]
            lab.set_position(first_point(demos[name]))
            lab.set_text(skill_text(name, 1 + len(more)))
            lab.set_color(c)

    def set_line(self, line, pts) -> None:
        pts = np.zeros((0, 2)) if pts is None else np.asarray(pts).reshape(-1, 2)
        line.set_data(pts[:, 0], pts[:, 1])

    def clear_completion(self) -> None:
        for ln in (
            self.completion,
            self.stop,
            self.baseline,
            self.replay,
            self.aligned_demo,
            self.checkpoints,
            self.partners,
            self.travel,
        ):
            self.set_line(ln, None)
        self.band.set_xy(np.zeros((1, 2)))
        self.band.set_visible(False)
        self.bands.set_path(Path(np.zeros((1, 2))))
        self.bands.set_visible(False)
        self.heading.set_visible(False)
        self.skill_label.set_text("")

    def set_completion(self, comp, *, demo=None, baseline=False, replay=False, alignment=False,
                       renditions: int = 1):
        """Show a :class:`~p2a.gui.completer.Completion` (``None`` clears it); ``renditions``:
        how many the recognised skill has."""
        self.clear_completion()
        if comp is None:
            return
        self._show_ink(comp)
        cls = comp.classification
        probs = dict(getattr(cls, "probabilities", {}) or {})
        if getattr(cls, "ambiguous", False):
            top = sorted(probs.items(), key=lambda kv: -kv[1])[:2]
            label = "ambiguous: " + " / ".join(f"{n} {p:.2f}" for n, p in top)
            colour = "0.4"
        else:
            label = f"{skill_text(comp.skill, renditions)}  p = {probs.get(comp.skill, float('nan')):.2f}"
            colour = self.cfg.colours["completion"]
        self.skill_label.set_text(label)
        self.skill_label.set_color(colour)
        if baseline and comp.baseline is not None:
            self.set_line(self.baseline, np.vstack([comp.prompt[-1:], comp.baseline.positions]))
        if replay and comp.replay is not None:
            self.set_line(self.replay, np.vstack([comp.prompt[-1:], comp.replay.positions]))
        if alignment:
            self._show_alignment(comp, demo)

    def _show_ink(self, comp) -> None:
        """The completion stroke by stroke (no line across a pen-up move, which is shown
        faint and dotted), each piece in its calibrated 95 % tube, the stop at its end."""
        ink, travel = comp.pieces
        self.set_line(self.completion, nan_joined(ink))
        self.set_line(self.travel, nan_joined(travel))
        tube = np.asarray(comp.prediction.tube(0.95), dtype=float).reshape(-1)
        sigmas, at = [], 0
        for i, piece in enumerate(ink):   # the first piece starts at the prompt: width 0
            n = len(piece) - (i == 0)
            sigmas.append(np.concatenate([[0.0] * (i == 0), tube[at:at + n]]))
            at += n
        ok = [len(s) == len(p) and np.all(np.isfinite(s)) for p, s in zip(ink, sigmas, strict=True)]
        if len(ink[0]) >= 2 and ok[0]:
            self.band.set_xy(band_polygon(ink[0], sigmas[0]))
            self.band.set_visible(True)
        rest = [(p, s) for p, s, good in zip(ink[1:], sigmas[1:], ok[1:], strict=True) if good]
        if rest:
            self.bands.set_path(bands_path(*zip(*rest, strict=True)))
            self.bands.set_visible(True)
        self.set_line(self.stop, ink[-1][-1:])

    def _show_alignment(self, comp, demo) -> None:
        T = comp.prediction.transform
        info = getattr(comp.prediction, "info", {}) or {}
        if demo is not None:
            shown = nan_joined(demo)
            demo = np.asarray(getattr(demo, "points", demo))   # checkpoints index all samples
            self.set_line(self.aligned_demo, T.apply(shown))
            pairs = [p for p in info.get("checkpoints", []) or [] if np.ndim(p) == 1 and len(p) == 2]
            try:
                ci = np.array([int(a) for a, _ in pairs], dtype=int)
                pj = np.array([int(b) for _, b in pairs], dtype=int)
            except (TypeError, ValueError):
                ci = pj = np.zeros(0, dtype=int)
            ok = (ci < len(demo)) & (pj < len(comp.prompt))
            self.set_line(self.checkpoints, T.apply(demo[ci[ok]]) if ok.any() else None)
            self.set_line(self.partners, comp.prompt[pj[ok]] if ok.any() else None)
        heading = info.get("heading_prompt")
        if heading is None:
            heading = float(T.angle) + float(info.get("heading_demo", 0.0) or 0.0)
        p0 = comp.prompt[0]
        length = 0.12 * self.cfg.board_size
        tip = p0 + length * np.array([np.cos(heading), np.sin(heading)])
        self.heading.xy = tuple(tip)
        self.heading.set_position(tuple(p0))
        self.heading.set_visible(True)

    def set_panel(
        self, names, current, probabilities=None, skill=None, ambiguous=False, pending=False,
        counts=None, unknown=None,
    ) -> None:
        """The library panel: one bar per skill, its probability for the current prompt;
        ``counts``: name -> number of renditions (shown as "name ×K" from K = 2);
        ``unknown``: the best-fitting skill of a prompt the open-set rule refused."""
        ax = self.panel
        for b in list(ax.patches):
            b.remove()
        for t in list(ax.texts):
            t.remove()
        labels = list(names)
        if pending and current not in labels:
            labels.append(current)
        probs = [(probabilities or {}).get(n, 0.0) for n in labels]
        y = np.arange(len(labels))  # first skill at the top (y axis inverted)
        colours = [self.skill_colour(i) for i in range(len(labels))]
        if pending and current not in names:
            colours[-1] = self.cfg.colours["demo"]
        ax.barh(y, probs, color=colours, height=0.7)
        ax.set_yticks(y)
        ticks = []
        for n in labels:
            t = skill_text(n, (counts or {}).get(n, 1)) + (" (untrained)" if n not in names else "")
            ticks.append(("> " if n == current else "") + t)
        ax.set_yticklabels(ticks, fontsize=9)
        ax.set_ylim(max(len(labels), 6) - 0.5, -0.5)
        for yi, p, n, tick in zip(y, probs, labels, ax.get_yticklabels(), strict=True):
            if probabilities:
                ax.text(min(p, 0.8) + 0.02, yi, f"{p:.2f}", va="center", fontsize=8)
            tick.set_weight("bold" if n == skill and probabilities else "normal")
        if not labels:
            ax.text(
                0.5,
                0.5,
                "no skills yet",
                ha="center",
                va="center",
                color="0.5",
                transform=ax.transAxes,
            )
        if probabilities and unknown is not None:
            title = f"unknown (best fit: {unknown})"
        elif probabilities:
            title = "ambiguous" if ambiguous else f"recognised: {skill}"
        else:
            title = "skill library"
        ax.set_title(title, fontsize=10)

    def set_info(self, text: str) -> None:
        self.info.set_text(text)

    def set_status(self, text: str, error: bool = False) -> None:
        self.status.set_text(text)
        self.status.set_color("#b00020" if error else "0.2")

    def show_help(self, on: bool) -> None:
        self.help.set_visible(bool(on))

    @property
    def interactive(self) -> bool:
        """Whether the canvas is on screen (TkAgg, QtAgg, ...) rather than Agg/PDF/SVG."""
        return getattr(self.fig.canvas, "required_interactive_framework", None) is not None

    # ------------------------------------------------------------------ drawing
    def start_fast(self) -> None:
        """While a stroke is drawn, repaint only the board's moving parts (blitting).

        Used on interactive canvases that can blit (TkAgg, QtAgg); a no-op elsewhere.
        """
        canvas = self.fig.canvas
        if self._fast or not (self.interactive and getattr(canvas, "supports_blit", False)):
            return
        for a in self.dynamic:
            a.set_animated(True)
        self._fast, self._bg = True, None
        canvas.draw_idle()  # the draw_event captures the background

    def stop_fast(self) -> None:
        if not self._fast:
            return
        for a in self.dynamic:
            a.set_animated(False)
        self._fast, self._bg = False, None
        self.fig.canvas.draw_idle()

    def _on_draw(self, event) -> None:
        if self._fast:
            self._bg = self.fig.canvas.copy_from_bbox(self.fig.bbox)
            for a in self.dynamic:
                self.fig.draw_artist(a)

    def redraw(self, force: bool = False, full: bool = False) -> None:
        """Ask for a redraw; off screen (Agg) nothing is shown, so only ``force`` draws.

        While a stroke is drawn (``start_fast``) only the moving parts are repainted, unless
        ``full`` (e.g. the library panel changed).
        """
        canvas = self.fig.canvas
        if self._fast and not full:
            if self._bg is not None:
                canvas.restore_region(self._bg)
                for a in self.dynamic:
                    self.fig.draw_artist(a)
                canvas.blit(self.fig.bbox)
            return
        if force or self.interactive:
            canvas.draw_idle()
