"""What every takeover scenario is checked and built from, once, before anything is simulated:
the world's settings, the goals, the model, and where the shapes lie on the board.

:meth:`p2a.sim.scenarios.base.Scenario.prepare` puts these together into a :class:`Setup`;
the scenario's run takes it as it is (nothing is checked or built twice).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from p2a.geometry.similarity import Similarity
from p2a.sim.physics.world_config import WorldConfig
from p2a.sim.takeover.outcome import Goals
from p2a.sim.takeover.settings import SettingError, check_goals, check_sim, resolve

__all__ = ["Setup", "board_demo", "similarity", "world_settings", "goal_settings", "build_model",
           "on_board", "AIR_CLEARANCE", "TAKEOVER_MODEL", "WORD_WIDTH", "WRITING_SPEED"]

#: the takeover apps' model (experiments.takeover, experiments.faults): GeoGP's default preset
#: with the tube calibrated on the demonstrator's own repeats (the operator repeats the
#: demonstrated skill), not on other demonstrations: ``default_repeat`` for a skill of one
#: rendition, ``few_shot_repeat_<K>`` for one that has learned more from use
TAKEOVER_MODEL = {"preset": "default", "calibration": "default_repeat",
                  "renditions": {"temperature": 0.01, "tempo_weight": 0.3,
                                 "calibration": "few_shot_repeat"}}


#: a word of the compound corpus is written on the board this wide (its larger bounding-box
#: side, m) and at this pen speed (m/s), one sample per 50 ms: the pace of handwriting,
#: slower than the bundled shapes' 2-6 cm/s
WORD_WIDTH, WRITING_SPEED = 0.14, 0.01


def board_demo(name: str) -> np.ndarray:
    """The demonstration ``name`` on the board (T, 2), m: a bundled demo as it is, or a word of
    :mod:`p2a.datasets.compound_corpus` written ``WORD_WIDTH`` wide at ``WRITING_SPEED``.

    >>> word = board_demo("word_hello_sans")
    >>> word.shape[1], round(float(np.ptp(word, axis=0).max()), 2)
    (2, 0.14)
    """
    from p2a.datasets.compound_corpus import get_compound
    from p2a.datasets.demos import DEFAULT_DT, demo_names, load_demo, resample

    if name in demo_names():
        return load_demo(name)
    points = get_compound(name).points
    lo, hi = points.min(axis=0), points.max(axis=0)
    centred = (points - (lo + hi) / 2) * (WORD_WIDTH / float(np.max(hi - lo)))
    return resample(centred, pen_speed=WRITING_SPEED, dt=DEFAULT_DT)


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
    """A checked scenario: its settings, the world config, the goals, the model (built once,
    not fitted), the shapes on the board.

    ``demos``: name → (T, d) demonstration as placed on the board; ``intended``: (K, d) the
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


def goal_settings(goals) -> Goals:
    """The goals (a :class:`Goals`, or overrides of its defaults), checked.

    >>> goal_settings({"ink_coverage": 0.9}).ink_coverage
    0.9
    """
    if isinstance(goals, Goals):
        goals = goals.as_dict()
    values = resolve(Goals().as_dict(), goals, "goals")
    check_goals(values)
    return Goals(**values)


def world_settings(sim) -> WorldConfig:
    """The world's settings (a :class:`WorldConfig`, or overrides of its defaults), checked.

    >>> world_settings({"dt": 0.002}).dt
    0.002
    """
    if isinstance(sim, WorldConfig):
        cfg = sim
    else:
        try:
            cfg = WorldConfig.from_config(sim)
        except ValueError as e:
            key = str(e).split("[")[-1].strip("]'\" ")
            raise SettingError(f"sim.{key}", (sim or {}).get(key), "is not a setting") from None
    check_sim(asdict(cfg))
    return cfg


def build_model(model):
    """The takeover's model, built once from its config (a GeoGP preset name or field dict;
    None: the project default), not fitted; a config it cannot build from is a
    :class:`SettingError` on ``model``."""
    from p2a.model.geogp import GeoGP

    if isinstance(model, GeoGP):
        return model
    try:
        return GeoGP.from_config("default" if model is None else model)
    except (ValueError, TypeError, KeyError) as e:
        raise SettingError("model", model, f"is not a usable model ({e})") from None


def on_board(board, points, key: str, value, what: str) -> None:
    """Refuse (``SettingError`` on ``key``) ``points`` (N, 2) that leave the board's drawable
    area."""
    inside = board.in_workspace(points)
    if not np.all(inside):
        u, v = np.asarray(points)[int(np.argmin(inside))]
        hu, hv = board.half
        raise SettingError(key, value, f"puts {what} off the board's drawable area at "
                           f"(u, v) = ({u:.3f}, {v:.3f}) m (|u| <= {hu:.3f}, |v| <= {hv:.3f})")


#: the pen must stay this far above the board in the air (m): no ink, no contact
AIR_CLEARANCE = 0.02
