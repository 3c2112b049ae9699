"""Settings of the drawing GUI: a dataclass, also the structured-config schema of the draw
app's ``gui`` node (Hydra/OmegaConf nodes and dicts convert)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from p2a.config import plain

DEFAULT_COLOURS = {
    "demo": "#1f77b4",  # the demo being drawn
    "skills": ["#4c72b0", "#55a868", "#8172b2", "#ccb974", "#64b5cd", "#dd8452"],
    "prompt": "#222222",
    "completion": "#c44e52",
    "band": "#c44e52",
    "stop": "#c44e52",
    "baseline": "#2ca02c",
    "replay": "#9467bd",
    "alignment": "#ff7f0e",
    "background": "#fbfbf7",
}


def model_fields(node) -> dict | None:
    """GeoGP fields for the SkillLibrary from a ``model`` config node.

    Accepts ``None`` (defaults), a preset name, a dict of GeoGP fields, or a node of the
    ``conf/model`` group, which wraps the fields as ``model: {_target_: p2a.GeoGP, ...}``.
    Hydra keys (``_target_`` ...) and null fields are dropped.

    >>> model_fields({"name": "geogp", "model": {"_target_": "p2a.GeoGP", "preset": "paper"}})
    {'preset': 'paper'}
    """
    if node is None:
        return None
    if isinstance(node, str):
        return {"preset": node}
    node = dict(plain(node))
    inner = node.get("model")
    if isinstance(inner, dict):  # a conf/model group entry wrapping the model
        target = inner.get("_target_", "p2a.GeoGP")
        if target not in ("p2a.GeoGP", "p2a.model.geogp.GeoGP"):
            raise ValueError(f"the drawing GUI needs a GeoGP model config, got {target}")
        node = inner
    elif node.get("_target_") not in (None, "p2a.GeoGP", "p2a.model.geogp.GeoGP"):
        raise ValueError(f"the drawing GUI needs a GeoGP model config, got {node['_target_']}")
    return {k: v for k, v in node.items() if not str(k).startswith("_") and v is not None}


@dataclass
class GuiConfig:
    """Everything the :class:`~p2a.gui.app.DrawingApp` can be told.

    ``board_size`` (m): side of the square board, centred at the origin. ``pen_speed`` (m/s)
    and ``dt`` (s): strokes are resampled by arc length to samples ``pen_speed*dt`` apart, the
    20 Hz input rate. ``relative_speed``: resample a prompt at ``pen_speed`` times the scale
    its alignment finds (default on), so that a smaller copy is not sampled more densely than
    its demo: GeoGP's per-step increments assume the demo's relative sampling, and the
    open-set rule refuses a prompt drawn off its demo's pace.
    ``model``: GeoGP fields used for every skill (``None``: the SkillLibrary's default).
    ``live_rate`` (Hz): most prediction updates per second while drawing a prompt;
    ``live_max_steps``: rollout guard while drawing, ``max_steps`` after the pen is lifted
    (``None``: the model's own guard). ``min_prompt``: fewest resampled prompt samples before
    predicting (raised to the model's own minimum). ``baseline_window``: window of the
    Cartesian GP baseline. ``session``: file for ``s``/``l``; ``export``: PNG for ``e``.
    ``end_pause_s`` (s): lifting the pen continues the same drawing (one skill or prompt of
    several strokes); the drawing ends once the pen has been up this long, or on ``Enter``.
    ``open_set``: the library's open-set rule, a bundled name of :mod:`p2a.skills.open_set`
    (default ``"default"``: a prompt no skill fits well enough is shown as unknown, not
    completed); ``None`` turns it off, also for a library loaded from a session.

    >>> GuiConfig.from_any({"pen_speed": 0.05}).pen_speed
    0.05
    >>> GuiConfig().open_set, GuiConfig.from_any({"open_set": None}).open_set
    ('default', None)
    >>> GuiConfig().end_pause_s
    1.0
    """

    board_size: float = 0.2
    pen_speed: float = 0.04
    dt: float = 0.05
    relative_speed: bool = True
    model: dict | None = None
    live_rate: float = 20.0
    live_max_steps: int = 80
    max_steps: int | None = None
    min_prompt: int = 4
    min_demo: int = 15
    baseline_window: int = 10
    session: str = "p2a_session.pt"
    export: str = "p2a_drawing.png"
    figsize: tuple = (11.0, 7.0)
    colours: dict = field(default_factory=lambda: dict(DEFAULT_COLOURS))
    open_set: str | None = "default"
    end_pause_s: float = 1.0

    def __post_init__(self):
        for name in ("board_size", "pen_speed", "dt", "live_rate", "end_pause_s"):
            v = getattr(self, name)
            if not isinstance(v, int | float) or not v > 0:
                raise ValueError(f"gui config: {name} must be a positive number, got {v!r}")
        for name in ("live_max_steps", "min_prompt", "min_demo", "baseline_window"):
            v = getattr(self, name)
            if not isinstance(v, int) or v < 1:
                raise ValueError(f"gui config: {name} must be a positive integer, got {v!r}")
        if self.open_set is not None:
            from p2a.skills.open_set import load_open_set

            if not isinstance(self.open_set, str):
                raise ValueError(f"gui config: open_set must be a bundled rule name or null, "
                                 f"got {self.open_set!r}")
            try:
                load_open_set(self.open_set)
            except ValueError as e:
                raise ValueError(f"gui config: open_set: {e}") from None
        colours = dict(DEFAULT_COLOURS)
        colours.update(self.colours or {})
        colours["skills"] = list(colours["skills"]) or list(DEFAULT_COLOURS["skills"])
        self.colours = colours
        self.figsize = tuple(self.figsize)
        self.model = model_fields(self.model)

    @classmethod
    def from_any(cls, cfg=None) -> GuiConfig:
        """Build from ``None``, a dict, an OmegaConf node or a ``GuiConfig``. The schema's
        checks: a key it lacks or a value of the wrong type raises ``ValueError``, as do the
        ranges of :meth:`__post_init__`."""
        if cfg is None:
            return cls()
        if isinstance(cfg, cls):
            return cfg
        try:
            node = OmegaConf.merge(OmegaConf.structured(cls), plain(cfg))
        except OmegaConfBaseException as e:
            raise ValueError(f"gui config: {e}".splitlines()[0]) from None
        return cls(**OmegaConf.to_container(node))

    def as_dict(self) -> dict:
        return asdict(self)
