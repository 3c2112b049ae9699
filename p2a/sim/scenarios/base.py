"""The extension point of the takeover: a :class:`Scenario` is its settings schema, how its
shapes are placed (:meth:`~Scenario.place`), how it runs (:meth:`~Scenario.run`) and how
its picture is drawn (:meth:`~Scenario.picture`); :func:`register` makes it known by name
to the takeover app (``scenario=<name>``), its ``--help``, the fault matrix and the config
store (the schema is the ``scenario/<name>`` config: no YAML is needed).

Example:
    >>> from dataclasses import dataclass
    >>> from p2a.sim.takeover.settings import TakeoverSettings, setting, text
    >>> @dataclass
    ... class StillSettings(TakeoverSettings):
    ...     name: str = setting("still", text)
    >>> class Still(Scenario):
    ...     name, schema, summary = "still", StillSettings, "the arm holds; nothing is drawn"
    ...     def place(self, sc, board):
    ...         dot = np.zeros((1, 2))
    ...         return {"demo": dot}, dot, "demo"
    >>> s = Still().prepare({"hold_time": 0.5}, model="default")
    >>> s.scenario["hold_time"], s.intended.shape
    (0.5, (1, 2))
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from p2a.sim.physics.whiteboard import Whiteboard
from p2a.sim.takeover.settings import resolve_settings
from p2a.sim.takeover.setup import Setup, build_model, goal_settings, world_settings

__all__ = ["Scenario", "register", "REGISTRY"]

#: scenario name -> the registered :class:`Scenario`
REGISTRY: dict[str, Scenario] = {}


class Scenario:
    """One takeover scenario. A subclass sets ``name``, ``schema`` (a settings dataclass
    deriving from :class:`~p2a.sim.takeover.settings.TakeoverSettings`, with a field
    ``name`` whose default is ``name``) and ``summary`` (one line for ``--help``), and
    defines :meth:`place` and :meth:`run`; :meth:`picture` draws the board by default.

    :meth:`prepare` checks every setting once and builds the model once; :meth:`run` takes
    what it prepared. Calling the scenario does both: ``PASSIVE({"truncate": 5})``.
    """

    name: ClassVar[str]
    schema: ClassVar[type]
    summary: ClassVar[str] = ""

    def settings(self, overrides=None) -> dict:
        """The scenario's settings with ``overrides`` merged in, every value checked
        (:func:`~p2a.sim.takeover.settings.resolve_settings`); a ``name`` given is ignored."""
        over = {k: v for k, v in dict(overrides or {}).items() if k != "name"}
        return resolve_settings(self.schema, over)

    def place(self, sc: dict, board) -> tuple[dict, np.ndarray, str]:
        """The demonstrations (name → (T, d) on the board), the intended shape (K, d) and the
        name of the demonstration it copies, checked against ``board``
        (:class:`~p2a.sim.physics.whiteboard.Whiteboard`, without a simulator). A shape of
        several strokes is a :class:`~p2a.drawing.Drawing` (demonstration and intended)."""
        raise NotImplementedError

    def run(self, setup: Setup, frame_hook=None):
        """Simulate the prepared ``setup`` (``frame_hook``: called with the world after
        every step); returns a :class:`~p2a.sim.takeover.report.TakeoverResult`."""
        raise NotImplementedError

    def picture(self, path, result):
        """Draw ``result`` to ``path`` (PNG): the board, seen from above."""
        from p2a.sim.physics.render import board_png

        return board_png(path, result)

    def prepare(self, scenario=None, sim=None, goals=None, model=None) -> Setup:
        """Check every setting (scenario, world, shapes, goals, model) and build the model:
        the one check and the one build of a run; raises
        :class:`~p2a.sim.takeover.settings.SettingError` naming the first bad key."""
        sc = self.settings(scenario)
        world = world_settings(sim)
        demos, intended, skill = self.place(sc, Whiteboard(None, **world.board))
        drawing = intended if hasattr(intended, "strokes") else None   # several strokes
        points = intended if drawing is None else drawing.points
        return Setup(self.name, sc, world, goal_settings(goals), build_model(model), demos,
                     np.asarray(points, float), skill, drawing)

    def __call__(self, scenario=None, sim=None, model=None, frame_hook=None, goals=None):
        """Prepare and run: ``scenario``, ``sim`` and ``goals`` are overrides of the defaults,
        ``model`` a GeoGP preset name or field dict."""
        return self.run(self.prepare(scenario, sim, goals, model), frame_hook)

    def __repr__(self) -> str:
        return f"<scenario {self.name}: {self.summary}>"


def register(scenario: Scenario) -> Scenario:
    """Make ``scenario`` known by its name (replacing one of that name) and store its schema
    in Hydra's config store as ``scenario/<name>``; returns it."""
    from hydra.core.config_store import ConfigStore

    default = getattr(scenario.schema(), "name", None)
    if default != scenario.name:
        raise ValueError(f"scenario {scenario.name!r}: its schema {scenario.schema.__name__} "
                         f"must have a field name defaulting to {scenario.name!r}, not {default!r}")
    REGISTRY[scenario.name] = scenario
    ConfigStore.instance().store(group="scenario", name=scenario.name, node=scenario.schema)
    return scenario

