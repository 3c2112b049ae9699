"""Drawing GUI: teach skills by drawing, prompt them, watch GeoGP complete them live.

    python -m experiments.draw                              # empty board
    python -m experiments.draw session=p2a_session.pt       # start from a saved session
    python -m experiments.draw demos=[alpha,s] model=geogp_paper gui.pen_speed=0.05
    python -m experiments.draw backend=Agg demos=[alpha,s,heart] prompt.demo=s \\
        overlays=[baseline] screenshot=docs/gui.png        # headless: one picture, then exit

Keys: see docs/gui.md or press h in the window.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from p2a.gui.config import GuiConfig

log = logging.getLogger(__name__)

OVERLAYS = ("baseline", "replay", "alignment")


@dataclass
class ScriptedPrompt:
    """A scripted prompt from a bundled demo (``demo: None``: none): its first ``fraction`` of
    samples, scaled, rotated and shifted (m)."""

    demo: str | None = None
    fraction: float = 0.4
    scale: float = 0.8
    angle_deg: float = 30.0
    shift: list[float] = field(default_factory=lambda: [0.01, -0.01])


def _gui_alignment() -> dict:
    # strokes are resampled by arc length (pen speed), so a prompt's sample count carries no
    # tempo: the GUI aligns without the default preset's tempo prior
    return {"name": "procrustes", "pace_range": None, "pace_weight": 0.0}


@dataclass
class DrawApp:
    """experiments.draw's settings. ``model``: a conf/model GeoGP entry; ``alignment``: the
    skills' alignment (p2a.alignment.procrustes.ProcrustesAlignment); ``backend``: matplotlib's
    (TkAgg, QtAgg, ...; None: its choice); ``session``: file loaded at start; ``demos``: bundled
    demos taught at start; ``overlays``: switched on at start (baseline, replay, alignment);
    ``screenshot``: PNG saved after start-up (headless: then exit); ``gui``: the window's."""

    model: Any = None
    alignment: Any = field(default_factory=_gui_alignment)
    backend: str | None = None
    session: str | None = None
    demos: list[str] = field(default_factory=list)
    overlays: list[str] = field(default_factory=list)
    prompt: ScriptedPrompt = field(default_factory=ScriptedPrompt)
    screenshot: str | None = None
    dpi: int = 80
    gui: GuiConfig = field(default_factory=GuiConfig)

    def __post_init__(self):
        for overlay in self.overlays:
            if overlay not in OVERLAYS:
                raise ValueError(f"unknown overlay {overlay!r}; use baseline, replay, alignment")


ConfigStore.instance().store(name="draw_schema", node=DrawApp)


def scripted_prompt(spec) -> np.ndarray | None:
    """A prompt from a bundled demo: its first ``fraction``, scaled, rotated and shifted."""
    if spec is None or spec.get("demo") is None:
        return None
    from p2a.datasets.demos import load_demo
    from p2a.geometry.similarity import Similarity

    demo = load_demo(spec.demo)
    k = max(2, int(round(float(spec.fraction) * len(demo))))
    T = Similarity(float(spec.scale), np.radians(float(spec.angle_deg)), np.asarray(spec.shift))
    return T.apply(demo[:k])


def laid_out(demos: list, board_size: float) -> list:
    """The demos side by side on the board, each centred in a cell of a grid (a skill does
    not depend on where its demo was drawn), shrunk to its cell where it is larger.

    >>> import numpy as np
    >>> a, b = laid_out([np.array([[0.0, 0.0], [0.02, 0.0]])] * 2, 0.2)
    >>> a[:, 0].mean() < 0 < b[:, 0].mean()
    True
    """
    import numpy as np

    if not demos:
        return []
    cols = int(np.ceil(np.sqrt(len(demos))))
    rows = int(np.ceil(len(demos) / cols))
    cell = board_size / max(cols, rows)
    out = []
    for i, d in enumerate(demos):
        d = np.asarray(d, dtype=np.float64)
        lo, hi = d.min(axis=0), d.max(axis=0)
        shrink = min(1.0, 0.85 * cell / max(float((hi - lo).max()), 1e-12))
        r, c = divmod(i, cols)
        centre = np.array([(c + 0.5) * cell - cols * cell / 2, rows * cell / 2 - (r + 0.5) * cell])
        out.append((d - (lo + hi) / 2) * shrink + centre)
    return out


def build(cfg: DictConfig, fig=None):
    """The :class:`~p2a.gui.DrawingApp` that ``cfg`` describes (without showing it)."""
    from p2a.datasets.demos import load_demo
    from p2a.gui import DrawingApp
    from p2a.gui.config import model_fields

    settings = OmegaConf.to_object(cfg)  # the schema's checks (DrawApp, GuiConfig)
    gui = OmegaConf.to_container(cfg.gui, resolve=True)
    gui["model"] = model_fields(settings.model)
    app = DrawingApp(gui, fig=fig)
    names = list(cfg.get("demos") or [])
    for name, demo in zip(names, laid_out([load_demo(n) for n in names], app.cfg.board_size)):
        app.teach(name, demo)
    if cfg.get("session"):
        app.attempt(app.load, cfg.session)  # a bad file ends up in the status line
    for overlay in settings.overlays:
        setattr(app, f"show_{overlay}", True)
    prompt = scripted_prompt(cfg.get("prompt"))
    if prompt is not None:
        app.set_prompt(prompt)
    elif cfg.get("overlays"):
        app.update_completion()
    return app


@hydra.main(config_path="../conf", config_name="draw", version_base=None)
def main(cfg: DictConfig) -> None:
    import matplotlib

    if cfg.get("backend"):
        matplotlib.use(cfg.backend)
    import matplotlib.pyplot as plt

    app = build(cfg)
    log.info("%s", app.message)
    if cfg.get("screenshot"):
        path = Path(cfg.screenshot)
        path.parent.mkdir(parents=True, exist_ok=True)
        app.fig.savefig(path, dpi=int(cfg.get("dpi", 80)))
        log.info("screenshot saved to %s", path)
    if app.view.interactive:
        plt.show()
    elif not cfg.get("screenshot"):
        log.warning("backend %s is not interactive: nothing to show (set backend=TkAgg or "
                    "QtAgg, or screenshot=PATH)", matplotlib.get_backend())


if __name__ == "__main__":
    main()
