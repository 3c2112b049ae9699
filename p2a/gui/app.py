"""The drawing GUI: teach skills by drawing, prompt them, watch GeoGP complete them live.

:class:`DrawingApp` holds the state (demos, the SkillLibrary, the prompt, overlay switches)
and the matplotlib event handlers; :class:`~p2a.gui.view.BoardView` draws it. Any matplotlib
backend works: interactive ones (TkAgg, QtAgg) for people, Agg for tests, which drive it with
synthetic events.

Example (headless):
    >>> import matplotlib; matplotlib.use("Agg")
    >>> from p2a.gui import DrawingApp
    >>> app = DrawingApp({"board_size": 0.2})
    >>> app.press_key("h")          # the key list
    >>> app.view.help.get_visible()
    True
"""

from __future__ import annotations

import copy
import logging
import time
from pathlib import Path

import numpy as np

from p2a.gui.completer import Completer
from p2a.gui.config import GuiConfig
from p2a.gui.session import Session, load_session, save_session
from p2a.gui.stroke import Sketch, nan_joined
from p2a.gui.view import BoardView, skill_text

log = logging.getLogger(__name__)

LEFT, RIGHT = 1, 3
ENDING_KEYS = {"enter", "return", "t", "T", "n", "s"}  # end an open drawing first


def _strokes_text(value) -> str:
    """``" in 3 strokes"`` for a drawing (or a count) of several strokes, else ``""``.

    >>> _strokes_text(3), _strokes_text(np.zeros((5, 2)))
    (' in 3 strokes', '')
    """
    n = value if isinstance(value, int) else getattr(value, "n_strokes", 1)
    return f" in {n} strokes" if n > 1 else ""


def _demo_value(demo):
    """A demo as the library takes it: a Drawing as it is, anything else as a float array."""
    from p2a.drawing import Drawing

    return demo if isinstance(demo, Drawing) else np.asarray(demo, dtype=np.float64)


def _sketch(kind: str, value) -> Sketch:
    """A :class:`Sketch` of ``value``: a ``(k, 2)`` array (one stroke) or a Drawing (pen up
    after its last stroke where it is ``lifted``)."""
    strokes = getattr(value, "strokes", None)
    if strokes is None:
        return Sketch(kind, [np.asarray(value, dtype=np.float64)])
    return Sketch(kind, strokes, value.gaps, lifted=value.lifted)


def _raw_value(sketch: Sketch):
    """A sketch's raw mouse samples: ``(N, 2)`` for one stroke, else a Drawing of them."""
    from p2a.drawing import Drawing

    raw = sketch.raw_strokes
    return raw[0] if len(raw) == 1 else Drawing(raw, sketch.gaps, lifted=not sketch.cut_short)


def _pending(meta: dict) -> Sketch | None:
    """The untrained demo a session's ``meta`` holds (one stroke, or several), or None."""
    strokes = meta.get("pending_strokes")
    if strokes:
        gaps = [None if g is None or g < 0 else g for g in meta.get("pending_gaps") or []]
        return Sketch("demo", strokes, gaps)
    pend = meta.get("pending")
    return Sketch("demo", [pend]) if pend else None


def _button(event) -> int | None:
    b = getattr(event, "button", None)
    try:
        return int(b)
    except (TypeError, ValueError):
        return None


class DrawingApp:
    """State and event handlers of the drawing GUI.

    Args:
        config: a :class:`~p2a.gui.config.GuiConfig`, dict or OmegaConf node.
        library: a SkillLibrary to start from (default: a new, empty one).
        fig: a matplotlib Figure to draw into (default: a new ``pyplot`` figure).

    Drawing a skill that is already trained and pressing ``t`` adds the drawing as another
    rendition of it (:meth:`SkillLibrary.learn <p2a.skills.library.SkillLibrary.learn>`); ``T`` makes it
    the skill's only rendition. Only strokes drawn with the left mouse are learned, never a
    completion the model predicted.

    Lifting the pen continues the same drawing: a skill or a prompt may have several strokes
    (characters, words with i-dots). A drawing ends once the pen has been up
    ``gui.end_pause_s`` (a timer, or the next press), on ``Enter``, when the other mouse button
    starts a drawing, or on a key that acts on it (``t``, ``n``, ``s`` ...). While a prompt is
    drawn the completion is recomputed from the drawing so far, every stroke included; when it
    ends, in full. A one-stroke drawing goes to the model as its ``(T, 2)`` array, exactly as
    before; one of several as a :class:`~p2a.drawing.Drawing`.

    A prompt the library's open-set rule finds no skill for (``gui.open_set``, on by default)
    is not completed: the board, the panel and the status line say "unknown" and name the
    best-fitting skill; ``gui.open_set: null`` turns the rule off (for a library passed in
    or loaded from a session too), so every prompt is completed as some skill.

    State a test or script may read: ``library``, ``demos`` (name -> ``(T, 2)`` or a Drawing, a
    skill's first rendition), ``drawing`` (the :class:`~p2a.gui.stroke.Sketch` open now, or
    None), ``pending`` / ``prompt`` (the demo not trained yet, the prompt), ``current``
    (the skill being taught), ``completion`` (the last :class:`~p2a.gui.completer.Completion`
    or None), ``unknown`` (the library's classification of the last prompt the open-set rule
    refused, else None), ``message`` (the status line), ``show_baseline`` / ``show_replay`` /
    ``show_alignment``.
    """

    def __init__(self, config=None, library=None, fig=None):
        self.cfg = GuiConfig.from_any(config)
        self.view = BoardView(self.cfg, fig)
        self.fig = self.view.fig
        self.library = self._ruled(library) if library is not None else self._new_library()
        self.completer = Completer(
            self.library, min_prompt=self.cfg.min_prompt, baseline_window=self.cfg.baseline_window
        )
        self.demos: dict[str, np.ndarray] = {}
        self.current = self._auto_name()
        self.pending: Sketch | None = None  # demo drawn for `current`, not trained yet
        self.prompt: Sketch | None = None
        self.drawing: Sketch | None = None  # open: the pen is down, or up less than end_pause_s
        self.clock = time.monotonic  # seconds; a test may put its own clock here
        self._timer = None
        self.completion = None
        self.unknown = None  # the classification of a prompt the open-set rule refused
        self.show_baseline = self.show_replay = self.show_alignment = False
        self.rename_buffer: str | None = None
        self.message = ""
        self._discard_armed = False
        self._undo: dict | None = None
        self._next_live = 0.0
        self._live_samples = 0
        self._connect()
        self._sync_library_demos()
        self.set_status("draw a demo with the left mouse, press t to train it; h: keys")
        self._refresh_panel()
        self.view.redraw()

    # ------------------------------------------------------------------ setup
    def _new_library(self):
        from p2a.skills.library import SkillLibrary

        return SkillLibrary(model=self.cfg.model, open_set=self.cfg.open_set)

    def _ruled(self, library):
        """``library`` with its open-set rule off if ``gui.open_set`` is null."""
        if self.cfg.open_set is None:
            library.open_set = None
        return library

    def _connect(self) -> None:
        canvas = self.fig.canvas
        manager = getattr(canvas, "manager", None)
        hid = getattr(manager, "key_press_handler_id", None)
        if hid is not None:  # matplotlib's own keys (s = save dialog, l = log scale, ...)
            canvas.mpl_disconnect(hid)
        self._cids = [
            canvas.mpl_connect("button_press_event", self._guard(self.on_press)),
            canvas.mpl_connect("motion_notify_event", self._guard(self.on_motion)),
            canvas.mpl_connect("button_release_event", self._guard(self.on_release)),
            canvas.mpl_connect("key_press_event", self._guard(self.on_key)),
        ]
        self._timer = canvas.new_timer(interval=int(1000 * self.cfg.end_pause_s))
        self._timer.single_shot = True   # a non-interactive canvas (Agg) never fires it
        self._timer.add_callback(self._guard(self.check_pause))

    def _guard(self, handler):
        """Wrap an event handler: errors go to the status line, never a traceback."""

        def run(*args):
            try:
                handler(*args)
            except (ValueError, OSError) as exc:
                self.set_status(str(exc), error=True)
            except Exception as exc:  # noqa: BLE001 - the GUI must survive anything
                log.debug("handler %s failed", handler.__name__, exc_info=True)
                self.set_status(f"internal error: {type(exc).__name__}: {exc}", error=True)
            self.view.redraw()

        run.__name__ = handler.__name__
        return run

    def _auto_name(self) -> str:
        taken = set(self.demos) | set(self.library.names)
        k = 1
        while f"skill{k}" in taken:
            k += 1
        return f"skill{k}"

    def _sync_library_demos(self) -> None:
        """Pick up demos of library skills this app has not seen (e.g. a library passed in)."""
        for name in self.library.names:
            if name not in self.demos:
                demo = self._library_demo(name)
                if demo is not None:
                    self.demos[name] = demo
        self._show_skills()

    def _library_demo(self, name):
        """Skill ``name``'s first rendition (a Drawing for one of several strokes), or None."""
        model = self.completer.skill_model(name)
        if model is None:
            return None
        renditions = getattr(model, "renditions", None)
        return _demo_value(renditions[0] if renditions else model.demo)

    @property
    def order(self) -> list[str]:
        """Skill names in display order (library order)."""
        return list(self.library.names)

    def renditions(self, name: str) -> int:
        """How many renditions skill ``name`` has (0 while it is not trained)."""
        return self.library.renditions(name) if name in self.library.names else 0

    def _counts(self) -> dict[str, int]:
        return {n: self.library.renditions(n) for n in self.library.names}

    def _show_skills(self) -> None:
        """The trained skills on the board: every rendition, labelled "name ×K" from K = 2."""
        extra = {}
        for n in self.library.names:
            model = self.completer.skill_model(n)
            if model is not None and len(model.renditions) > 1:
                extra[n] = [_demo_value(r) for r in model.renditions[1:]]
        self.view.set_skills(self.demos, self.order, extra)

    # ------------------------------------------------------------------ status / panel
    def set_status(self, text: str, error: bool = False) -> None:
        self.message = text
        self.view.set_status(("! " if error else "") + text, error)

    def _refresh_panel(self) -> None:
        comp = self.completion
        cls = comp.classification if comp is not None else self.unknown
        self.view.set_panel(
            self.library.names,
            self.current,
            probabilities=dict(cls.probabilities) if cls is not None else None,
            skill=comp.skill if comp is not None else None,
            ambiguous=bool(getattr(cls, "ambiguous", False)),
            pending=self.pending is not None and self.current not in self.library.names,
            counts=self._counts(),
            unknown=None if comp is not None or cls is None else cls.best,
        )

    def _refresh_info(self) -> None:
        comp = self.completion
        lines = []
        if comp is None and self.unknown is not None:
            probs = sorted(self.unknown.probabilities.items(), key=lambda kv: -kv[1])
            lines.append(f"unknown (best fit {self.unknown.best}): no skill fits well enough")
            lines += [f"  p({n}) = {p:.2f}" for n, p in probs[:4]]
        if comp is not None:
            pred, cls = comp.prediction, comp.classification
            probs = sorted(cls.probabilities.items(), key=lambda kv: -kv[1])
            head = ("ambiguous" if getattr(cls, "ambiguous", False)
                    else f"skill  {skill_text(comp.skill, self.renditions(comp.skill))}")
            lines.append(head)
            lines += [f"  p({n}) = {p:.2f}" for n, p in probs[:4]]
            ink = len(comp.pieces[0])
            lines.append(f"prompt {len(comp.prompt)} samples{_strokes_text(comp.drawing)}, "
                         f"+{len(pred.positions)} predicted{_strokes_text(ink)}")
            lines.append(f"stop   {pred.stop_reason}  ({1000 * comp.seconds:.0f} ms)")
            if self.show_alignment:
                T = pred.transform
                info = getattr(pred, "info", {}) or {}
                lines.append(
                    f"align  {info.get('alignment', '?')}: scale {T.scale:.3f}, "
                    f"rotation {np.degrees(T.angle):.1f} deg"
                )
                if "heading_prompt" in info:
                    lines.append(f"       heading {np.degrees(info['heading_prompt']):.1f} deg")
                cps = info.get("checkpoints")
                if cps is not None:
                    fb = " (fallback)" if info.get("fallback") else ""
                    lines.append(f"       checkpoints reached {len(cps)}{fb}")
            for note in comp.notes:
                lines.append(note)
        overlays = [
            k
            for k, on in (
                ("baseline", self.show_baseline),
                ("replay", self.show_replay),
                ("alignment", self.show_alignment),
            )
            if on
        ]
        lines.append("overlays: " + (", ".join(overlays) if overlays else "none"))
        self.view.set_info("\n".join(lines))

    # ------------------------------------------------------------------ mouse
    def on_press(self, event) -> None:
        if self._toolbar_busy():
            return
        if event.inaxes is self.view.panel and _button(event) == LEFT:
            self._select_from_panel(event.ydata)
            return
        if event.inaxes is not self.view.board or event.xdata is None:
            return
        kind = {LEFT: "demo", RIGHT: "prompt"}.get(_button(event))
        if kind is not None:
            self.pen_down(kind, event.xdata, event.ydata)

    def pen_down(self, kind: str, x: float, y: float) -> None:
        """Put the pen down for a ``"demo"`` or ``"prompt"`` stroke at ``(x, y)``: the next
        stroke of the open drawing of that kind, else the first of a new one."""
        d = self.drawing
        if d is not None and (d.kind != kind or self._pause_over()):
            self.end_drawing()
            d = None
        self._stop_timer()
        if d is None:
            d = self.drawing = Sketch(kind)
            self._live_samples, self._next_live = 0, 0.0
        d.begin(x, y, self.clock())
        what = f"a demo of '{self.current}'" if kind == "demo" else "a prompt"
        self.set_status(f"drawing {what}" + (f", stroke {d.n_strokes}" if d.n_strokes > 1 else ""))
        self.view.start_fast()
        self._draw_stroke()

    def on_motion(self, event) -> None:
        s = self.drawing
        if s is None or not s.down or event.inaxes is not self.view.board or event.xdata is None:
            return
        if not s.add(event.xdata, event.ydata):
            return
        self._draw_stroke()
        if s.kind == "prompt":
            self._live_update()

    def on_release(self, event) -> None:
        d = self.drawing
        if d is None or not d.down:
            return
        if event.inaxes is self.view.board and event.xdata is not None:
            d.add(event.xdata, event.ydata)
        self.pen_up()

    def pen_up(self) -> None:
        """Lift the pen: the drawing stays open for its next stroke until ``end_pause_s``
        passes, ``Enter`` is pressed or the other button draws. A prompt is completed as it
        stands (live: ``live_max_steps``, no overlays)."""
        d = self.drawing
        d.lift(self.clock())
        self.view.stop_fast()
        self._start_timer()
        n = d.samples(self.cfg.pen_speed, self.cfg.dt)
        tail = f"; draw on, or Enter / a {self.cfg.end_pause_s:g} s pause ends it"
        if d.kind == "prompt" and n >= 2:
            self.prompt = d
            self.update_completion(final=False, stroke=d)
            failed = self.completion is None and self.unknown is None
            self.set_status(self.message + " (pen up)" + tail, error=failed)
        else:
            what = f"demo of '{self.current}'" if d.kind == "demo" else "prompt"
            self.set_status(f"{what}: {n} samples{_strokes_text(d)} so far" + tail)
        self._draw_stroke()

    def end_drawing(self) -> bool:
        """End the open drawing (``Enter``, the pause, the other button or a key that acts on
        it): a demo waits for ``t``, a prompt is completed in full. True if one was open."""
        d = self.drawing
        self._stop_timer()
        if d is None:
            return False
        self.drawing = None
        if d.down:
            d.lift(self.clock())
            self.view.stop_fast()
        n = d.samples(self.cfg.pen_speed, self.cfg.dt)
        if n < 2:
            self.set_status(f"that was a dot, not a {d.kind}: press and drag", error=True)
        elif d.kind == "demo":
            self.pending = d
            self._discard_armed = False
            k = self.renditions(self.current)
            self.set_status(f"demo for '{self.current}': {n} samples{_strokes_text(d)}; " + (
                "t: train it" if k == 0 else f"t: add it as rendition {k + 1}, T: make it the only one"))
        else:
            self.prompt = d
            self.update_completion(final=True)
        self._draw_stroke()
        self._refresh_panel()
        return True

    def check_pause(self) -> None:
        """End the open drawing if the pen has been up ``end_pause_s`` (the timer's callback;
        early, it waits the rest)."""
        d = self.drawing
        if d is None or d.down or d.lifted_at is None:
            return
        left = d.lifted_at + self.cfg.end_pause_s - self.clock()
        if left > 1e-3:
            self._start_timer(left)
        else:
            self.end_drawing()

    def _pause_over(self) -> bool:
        d = self.drawing
        return (d is not None and not d.down and d.lifted_at is not None
                and self.clock() - d.lifted_at >= self.cfg.end_pause_s)

    def _start_timer(self, seconds: float | None = None) -> None:
        t = self._timer
        if t is not None:
            t.stop()
            t.interval = max(1, int(round(1000 * (seconds or self.cfg.end_pause_s))))
            t.start()

    def _stop_timer(self) -> None:
        if self._timer is not None:
            self._timer.stop()

    def _toolbar_busy(self) -> bool:
        tb = getattr(self.fig.canvas, "toolbar", None)
        return bool(getattr(tb, "mode", ""))

    def _select_from_panel(self, ydata) -> None:
        names = list(self.library.names)
        if ydata is None or not names:
            return
        i = int(round(ydata))
        if 0 <= i < len(names):
            if self.pending is not None and self.current not in names:
                self.set_status(f"'{self.current}' is not trained yet: t trains it", error=True)
                return
            self.current = names[i]
            self.set_status(f"selected '{self.current}' (m: rename, left mouse + t: add a rendition)")
            self._refresh_panel()

    def _draw_stroke(self) -> None:
        s = self.drawing
        cfg = self.cfg
        pend = s if s is not None and s.kind == "demo" else self.pending
        prm = s if s is not None and s.kind == "prompt" else self.prompt
        self.view.set_line(self.view.pending, None if pend is None else pend.raw_array)
        self.view.set_line(self.view.prompt,
                           None if prm is None else nan_joined(prm.point_strokes(cfg.pen_speed, cfg.dt)))

    # ------------------------------------------------------------------ prediction
    def _live_update(self) -> None:
        """Predict while the prompt is drawn: once per new 20 Hz sample, throttled in wall time."""
        s = self.drawing
        n = s.samples(self.cfg.pen_speed, self.cfg.dt)
        now = time.perf_counter()
        if n <= self._live_samples or now < self._next_live:
            return
        if n < self.completer.required_prompt():  # too short yet: no error flashing
            return
        self._live_samples = n
        took = self.update_completion(final=False, stroke=s)
        self.view.redraw(full=True)  # the panel and info changed too
        self._next_live = time.perf_counter() + max(1.0 / self.cfg.live_rate, took)

    def update_completion(self, final: bool = True, stroke: Sketch | None = None) -> float:
        """Recompute and show the completion of the prompt (or of ``stroke``, the drawing
        being drawn: every stroke so far); returns the seconds it took."""
        stroke = stroke if stroke is not None else self.prompt
        self.unknown = None
        if stroke is None:
            self.completion = None
            self._show_completion()
            return 0.0
        steps = self.cfg.max_steps if final else self.cfg.live_max_steps
        t0 = time.perf_counter()
        try:
            pts, speed = self._prompt_points(stroke)
            comp = self.completer.complete(
                pts,
                steps,
                demos=self.demos,
                baseline=final and self.show_baseline,
                replay=final and self.show_replay,
            )
        except ValueError as exc:
            self.completion = None
            self.unknown = getattr(exc, "classification", None)   # the open-set rule refused it
            self._show_completion()
            self.set_status(str(exc), error=self.unknown is None)
            return time.perf_counter() - t0
        if speed != 1.0:
            comp.notes.append(f"prompt sampled at {speed:.2f} x pen speed (its scale)")
        self.completion = comp
        self._show_completion()
        cls = comp.classification
        what = "ambiguous" if getattr(cls, "ambiguous", False) else f"'{comp.skill}'"
        self.set_status(
            f"{what}: predicted {len(comp.prediction.positions)} samples"
            f"{_strokes_text(len(comp.pieces[0]))} "
            f"({comp.prediction.stop_reason})" + ("" if final else " ...")
        )
        return time.perf_counter() - t0

    def _prompt_points(self, stroke: Sketch) -> tuple[object, float]:
        """The prompt as the model takes it (a trajectory, or a Drawing of several strokes),
        and the pen-speed factor used.

        With ``relative_speed`` the prompt is resampled at ``pen_speed`` times the scale the
        recognised skill's alignment finds (two passes), so a prompt drawn at 70 % size is
        sampled like a 70 % copy of its demo rather than 1/0.7 times more densely.
        """
        cfg = self.cfg
        pts = stroke.value(cfg.pen_speed, cfg.dt)
        need = self.completer.required_prompt()
        if not cfg.relative_speed or not self.library.names or len(pts) < need:
            return pts, 1.0
        best, factor = pts, 1.0
        for _ in range(2):
            lam = self.completer.scale_for(best)
            if lam is None or not 0.05 < lam < 20.0:
                break
            if abs(lam - factor) < 1e-3 * factor:
                break
            trial = stroke.value(cfg.pen_speed * lam, cfg.dt)
            if len(trial) < need:
                break
            best, factor = trial, lam
        return best, factor

    def _show_completion(self) -> None:
        comp = self.completion
        self.view.set_completion(
            comp,
            demo=None if comp is None else self.demos.get(comp.skill),
            baseline=self.show_baseline,
            replay=self.show_replay,
            alignment=self.show_alignment,
            renditions=1 if comp is None else max(self.renditions(comp.skill), 1),
        )
        self._refresh_panel()
        self._refresh_info()

    # ------------------------------------------------------------------ keys
    def attempt(self, fn, *args) -> None:
        """Call ``fn(*args)`` as an event handler would: errors go to the status line."""
        self._guard(fn)(*args)

    def press_key(self, key: str) -> None:
        """Act as if ``key`` was pressed (for scripts; errors go to the status line)."""
        self._guard(self._handle_key)(key)

    def on_key(self, event) -> None:
        self._handle_key(event.key)

    def _handle_key(self, key) -> None:
        if key is None:
            return
        if self.rename_buffer is not None:
            self._rename_key(key)
            return
        if key in ENDING_KEYS and self.end_drawing() and key in ("enter", "return"):
            return
        action = {
            "enter": self._nothing_to_end,
            "return": self._nothing_to_end,
            "t": self.train,
            "T": lambda: self.train(replace=True),
            "n": self.new_skill,
            "m": self.start_rename,
            "b": lambda: self.toggle("baseline"),
            "r": lambda: self.toggle("replay"),
            "a": lambda: self.toggle("alignment"),
            "s": self.save,
            "l": self.load,
            "e": self.export,
            "c": self.clear,
            "u": self.undo,
            "h": self.toggle_help,
        }.get(key)
        if action is not None:
            action()

    def _nothing_to_end(self) -> None:
        self.set_status("Enter ends a drawing: there is none open (draw with the mouse)")

    def toggle_help(self) -> None:
        self.view.show_help(not self.view.help.get_visible())

    def toggle(self, which: str) -> None:
        """Switch an overlay (``baseline``, ``replay`` or ``alignment``) on or off."""
        attr = f"show_{which}"
        setattr(self, attr, not getattr(self, attr))
        on = getattr(self, attr)
        if self.prompt is not None and self.library.names:
            self.update_completion(final=True)
        else:
            self._show_completion()
        self.set_status(f"{which} overlay {'on' if on else 'off'}")

    # ------------------------------------------------------------------ skills
    def train(self, replace: bool = False) -> None:
        """Train the drawn demo as skill ``current``: a new skill, or another rendition of a
        trained one (``replace``: its only rendition, the others dropped). A demo still being
        drawn ends here; one of several strokes is learned as a Drawing."""
        if self.drawing is not None and self.drawing.kind == "demo":
            self.end_drawing()
        if self.pending is None:
            raise ValueError("no demo to train: draw one with the left mouse first")
        # only the person's left-mouse strokes are learned, never a predicted completion
        demo = self.pending.value(self.cfg.pen_speed, self.cfg.dt)
        if len(demo) < self.cfg.min_demo:
            raise ValueError(f"demo too short: {len(demo)} of {self.cfg.min_demo} samples; draw a longer one")
        name = self.current
        k = self._learn(name, demo, replace=replace)
        self.pending = None
        self._draw_stroke()
        self._show_skills()
        what = f"trained '{name}'" if k == 1 else f"added rendition {k} to '{name}'"
        what += f" ({len(demo)} samples{_strokes_text(demo)})"
        self.set_status(f"{what}; n: new skill, m: rename")
        if self.prompt is not None:
            self.update_completion(final=True)
            self.set_status(f"{what}; prompt re-completed")
        self._refresh_panel()

    def _learn(self, name: str, demo, replace: bool = False) -> int:
        """Add skill ``name``, or one more rendition of it (``replace``: refit it on ``demo``
        alone); returns its number of renditions. On failure the library is as it was
        (SkillLibrary's rule)."""
        demo = _demo_value(demo)
        if name in self.library.names and not replace:
            k = self.library.learn(name, demo)
        else:
            self.library.add(name, demo, replace=name in self.library.names)
            self.demos[name] = demo
            k = 1
        self.completer.forget(name)
        return k

    def teach(self, name: str, demo) -> int:
        """Add skill ``name`` from a ``(T, 2)`` demo or a Drawing without drawing it (scripts,
        start-up); a name already trained gets it as another rendition. Returns its number of
        renditions."""
        demo = _demo_value(demo)
        k = self._learn(name, demo)
        self._show_skills()
        if self.current == name or self.current in self.library.names:
            self.current = self._auto_name()
        self._refresh_panel()
        self.set_status(f"taught '{name}' ({len(demo)} samples{_strokes_text(demo)}"
                        + (f", rendition {k})" if k > 1 else ")"))
        return k

    def set_prompt(self, points) -> None:
        """Use ``points`` ``(k, 2)`` (or a Drawing: its strokes) as the prompt, as if drawn
        with the right mouse and ended."""
        self.drawing = None
        self._stop_timer()
        self.prompt = _sketch("prompt", points)
        self._draw_stroke()
        self.update_completion(final=True)

    def new_skill(self) -> None:
        """Start teaching another skill (a second ``n`` discards an untrained demo)."""
        if self.pending is not None and not self._discard_armed:
            self._discard_armed = True
            raise ValueError(f"the demo of '{self.current}' is not trained: t trains it, n again discards it")
        self.pending = None
        self._discard_armed = False
        self.current = self._auto_name()
        self._draw_stroke()
        self._refresh_panel()
        self.set_status(f"new skill '{self.current}': draw its demo with the left mouse")

    def start_rename(self) -> None:
        self.rename_buffer = ""
        self._rename_status()

    def _rename_status(self) -> None:
        self.set_status(f"rename '{self.current}' to: {self.rename_buffer}_   (Enter: ok, Esc: cancel)")

    def _rename_key(self, key: str) -> None:
        if key == "escape":
            self.rename_buffer = None
            self.set_status("rename cancelled")
        elif key == "backspace":
            self.rename_buffer = self.rename_buffer[:-1]
            self._rename_status()
        elif key in ("enter", "return"):
            new = self.rename_buffer.strip()
            self.rename_buffer = None
            self.rename(self.current, new)
        elif len(key) == 1 and (key.isalnum() or key in "_-. "):
            self.rename_buffer += key
            self._rename_status()

    def rename(self, old: str, new: str) -> None:
        """Rename skill ``old`` (trained or being taught) to ``new``."""
        if not new:
            raise ValueError("a skill name cannot be empty")
        if new == old:
            return
        if (new in self.library.names or new in self.demos) and old not in self.library.names:
            # an untrained drawing named like a trained skill: t adds it as a rendition of it
            self.current = new
            self._refresh_panel()
            k = self.library.renditions(new) + 1 if new in self.library.names else 1
            self.set_status(f"'{new}' is trained: t adds this drawing as its rendition {k}"
                            if self.pending is not None else
                            f"'{new}' is trained: draw it again and press t to add rendition {k}")
            return
        if new in self.library.names or new in self.demos:
            raise ValueError(f"there already is a skill called '{new}' (select it and draw it "
                             "again to add a rendition)")
        if old in self.library.names:
            self.library.rename(old, new)
            if old in self.demos:
                self.demos[new] = self.demos.pop(old)
            self.completer.forget(old)
        if self.current == old:
            self.current = new
        if self.completion is not None and self.completion.skill == old:
            self.update_completion(final=True)
        self._show_skills()
        self._refresh_panel()
        self.set_status(f"renamed '{old}' to '{new}'")

    # ------------------------------------------------------------------ session
    def session(self) -> Session:
        """The current state as a :class:`~p2a.gui.session.Session`."""
        demos = dict(self.demos)
        meta = {
            "pen_speed": self.cfg.pen_speed,
            "dt": self.cfg.dt,
            "board_size": self.cfg.board_size,
        }
        if self.pending is not None:
            raw = self.pending.raw_strokes
            if len(raw) == 1:
                meta["pending"] = raw[0].tolist()
            else:
                meta["pending_strokes"] = [r.tolist() for r in raw]
                meta["pending_gaps"] = [-1.0 if g is None else g for g in self.pending.gaps]
        prompt = None if self.prompt is None else _raw_value(self.prompt)
        return Session(demos, self.library, prompt, self.current, meta)

    def save(self, path=None) -> None:
        """Save the session (``s``) to ``path`` or the configured file."""
        path = Path(path or self.cfg.session)
        save_session(path, self.session())
        self.set_status(f"saved {len(self.library.names)} skills to {path}")

    def load(self, path=None) -> None:
        """Load a session (``l``); ``u`` undoes it. A bad file leaves everything as it was."""
        path = Path(path or self.cfg.session)
        ses = load_session(path)  # raises ValueError before anything changes
        self._snapshot()
        self._restore(ses)
        self.set_status(f"loaded {len(self.library.names)} skills from {path} (u: undo)")

    def _restore(self, ses: Session) -> None:
        self.library = self._ruled(ses.library) if ses.library is not None else self._new_library()
        self.completer = Completer(
            self.library, min_prompt=self.cfg.min_prompt, baseline_window=self.cfg.baseline_window
        )
        self.demos = {k: v for k, v in ses.demos.items()}
        self.pending = _pending(ses.meta)
        self.prompt = _sketch("prompt", ses.prompt) if ses.prompt is not None else None
        self.drawing = None
        self._stop_timer()
        self._sync_library_demos()
        self.current = ses.current or self._auto_name()
        self._show_skills()
        self._draw_stroke()
        if self.prompt is not None and self.library.names:
            self.update_completion(final=True)
        else:
            self.completion = None
            self.unknown = None
            self._show_completion()
        self._refresh_panel()

    def _snapshot(self) -> None:
        self._undo = {
            "session": self.session(),
            "library": self.library,
            "demos": copy.deepcopy(self.demos),
        }

    def clear(self) -> None:
        """Clear the board and the library (``c``); ``u`` brings it back."""
        self._snapshot()
        self._restore(Session(current=None))
        self.current = self._auto_name()
        self._refresh_panel()
        self.set_status("cleared (u: undo)")

    def undo(self) -> None:
        """Undo the last clear or load."""
        if self._undo is None:
            raise ValueError("nothing to undo")
        snap, self._undo = self._undo, None
        ses = snap["session"]
        ses.library = snap["library"]
        ses.demos = snap["demos"]
        self._restore(ses)
        self.set_status("restored")

    def export(self, path=None) -> None:
        """Save the figure as a PNG (``e``)."""
        path = Path(path or self.cfg.export)
        path.parent.mkdir(parents=True, exist_ok=True)
        was = self.view.help.get_visible()
        self.view.show_help(False)
        try:
            self.fig.savefig(path, dpi=100)
        finally:
            self.view.show_help(was)
        self.set_status(f"exported the figure to {path}")
