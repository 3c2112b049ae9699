"""Everything a takeover scenario needs, checked before anything is simulated: its settings,
the world's, the goals, the model, and where the shapes lie on the board."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from p2a.geometry.similarity import Similarity
from p2a.sim.physics.whiteboard import Whiteboard
from p2a.sim.physics.world_config import WorldConfig
from p2a.sim.takeover.outcome import Goals
from p2a.sim.takeover.settings import SettingError, check_goals, check_sim, resolve, resolve_scenario

__all__ = ["Setup", "prepare", "similarity"]


def similarity(points, scale=1.0, angle_deg=0.0, at=(0.0, 0.0)) -> np.ndarray:
    """Rotate / scale ``points`` (T, 2) about their centroid and move the centroid to ``at``.

    Example:
        >>> similarity([[0.0, 0.0], [2.0, 0.0]], scale=0.5, at=(1.0, 1.0)).tolist()
        [[0.5, 1.0], [1.5, 1.0]]
    """
    P = np.asarray(points, float)
    return Similarity.about(P.mean(axis=0), scale, math.radians(angle_deg), at).apply(P)


@dataclass
class Setup:
    """A checked scenario: settings, world config, goals, model config, shapes on the board.

    ``demos``: name → (T, 2) demonstration as placed on the board; ``intended``: (K, 2) the
    shape the operator means to draw; ``skill``: the name in ``demos`` it is a copy of.
    """

    name: str
    scenario: dict
    world: WorldConfig
    goals: Goals
    model: object
    demos: dict
    intended: np.ndarray
    skill: str


def _goals(goals) -> Goals:
    values = resolve(Goals().as_dict(), goals, "goals")
    check_goals(values)
    return Goals(**values)


def _world(sim) -> WorldConfig:
    try:
        cfg = WorldConfig.from_config(sim)
    except ValueError as e:
        key = str(e).split("[")[-1].strip("]'\" ")
        raise SettingError(f"sim.{key}", (sim or {}).get(key), "is not a setting") from None
    check_sim(asdict(cfg))
    return cfg


def _model(model):
    from p2a.model.geogp import GeoGP

    try:
        GeoGP.from_config("default" if model is None else model)
    except (ValueError, TypeError, KeyError) as e:
        raise SettingError("model", model, f"is not a usable model ({e})") from None
    return model


def _on_board(board: Whiteboard, points, key: str, value, what: str) -> None:
    inside = board.in_workspace(points)
    if not np.all(inside):
        u, v = np.asarray(points)[int(np.argmin(inside))]
        hu, hv = board.half
        raise SettingError(key, value, f"puts {what} off the board's drawable area at "
                           f"(u, v) = ({u:.3f}, {v:.3f}) m (|u| <= {hu:.3f}, |v| <= {hv:.3f})")


#: the pen must stay this far above the board in the air (m): no ink, no contact
AIR_CLEARANCE = 0.02


def _spatial_shapes(sc: dict, board: Whiteboard) -> tuple[dict, np.ndarray]:
    """The spatial skill (T, 3) in the board frame (u, v, h) — the space curve scaled so its
    bounding box's longest side is ``size`` and its box centre put at ``demo_at`` — and the
    operator's copy, scaled, turned by ``angle_deg`` about the board normal and tilted by
    ``tilt_deg`` about the board's u axis about its centre, which goes to ``intended.at``."""
    from scipy.spatial.transform import Rotation

    from p2a.datasets.space_corpus import get_space_shape

    pts = get_space_shape(sc["shape"]).points
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    demo = Similarity.about((lo + hi) / 2, sc["size"] / float((hi - lo).max()), np.eye(3),
                            sc["demo_at"]).apply(pts)
    it = sc["intended"]
    turn = Rotation.from_euler("zx", [it["angle_deg"], it["tilt_deg"]], degrees=True).as_matrix()
    intended = Similarity.about(np.asarray(sc["demo_at"], float), it["scale"], turn,
                                it["at"]).apply(demo)
    for key, value, what, path in (("scenario.demo_at", sc["demo_at"], "the demonstration", demo),
                                   ("scenario.intended", it, "the intended copy", intended)):
        if path[:, 2].min() < AIR_CLEARANCE:
            raise SettingError(key, value, f"brings {what} within {AIR_CLEARANCE * 100:g} cm of "
                               f"the board (lowest h = {path[:, 2].min():.3f} m)")
        _on_board(board, path[:, :2], key, value, what)
    return {"demo": demo}, intended


def prepare(name: str, scenario=None, sim=None, goals=None, model=None) -> Setup:
    """Check every setting of scenario ``name`` (``"passive"`` or ``"active"``) and place its
    shapes; raises :class:`~p2a.sim.takeover.settings.SettingError` naming the first bad key.

    Example:
        >>> s = prepare("passive")
        >>> s.intended.shape[1], s.goals.ink_error_mm
        (2, 5.0)
    """
    from p2a.datasets.demos import load_demo

    sc = resolve_scenario(name, {k: v for k, v in dict(scenario or {}).items() if k != "name"})
    world = _world(sim)
    board = Whiteboard(None, **world.board)
    if name == "spatial":
        demos, intended = _spatial_shapes(sc, board)
        return Setup(name, sc, world, _goals(goals), _model(model), demos, intended, "demo")
    if name == "passive":
        demos = {"demo": similarity(load_demo(sc["demo"]), at=sc["demo_at"])}
        skill = "demo"
        if sc["draw_demo"]:
            _on_board(board, demos["demo"], "scenario.demo_at", sc["demo_at"], "the demonstration")
    else:
        demos = {k: similarity(load_demo(k), at=at) for k, at in sc["library"].items()}
        skill = sc["skill"]
    intended = similarity(demos[skill], **sc["intended"])
    _on_board(board, intended[:1], "scenario.intended.at", sc["intended"]["at"],
              "the intended shape's start")
    return Setup(name, sc, world, _goals(goals), _model(model), demos, intended, skill)
