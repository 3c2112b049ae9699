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
           "on_board", "file_demo", "AIR_CLEARANCE", "TAKEOVER_MODEL", "WORD_WIDTH", "WRITING_SPEED"]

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


def board_demo(name: str, dt: float | None = None) -> np.ndarray:
    """The demonstration ``name`` on the board (T, 2), m, sampled every ``dt`` s (default
    0.05): a bundled demo as it is, a word of :mod:`p2a.datasets.compound_corpus` written
    ``WORD_WIDTH`` wide at ``WRITING_SPEED``, or a person's own file (:func:`file_demo`).

    >>> word = board_demo("word_hello_sans")
    >>> word.shape[1], round(float(np.ptp(word, axis=0).max()), 2)
    (2, 0.14)
    """
    from p2a.datasets.compound_corpus import compound_names, get_compound
    from p2a.datasets.demos import DEFAULT_DT, demo_names, load_demo, resample

    dt = DEFAULT_DT if dt is None else float(dt)
    if name in demo_names():
        demo = load_demo(name)
        if np.isclose(dt, DEFAULT_DT):
            return demo
        return resample(demo, times=np.arange(len(demo)) * DEFAULT_DT, dt=dt)
    if name not in compound_names(kinds="word"):
        return file_demo(name, dt)
    points = get_compound(name).points
    lo, hi = points.min(axis=0), points.max(axis=0)
    centred = (points - (lo + hi) / 2) * (WORD_WIDTH / float(np.max(hi - lo)))
    return resample(centred, pen_speed=WRITING_SPEED, dt=dt)


#: a person's file whose longest side is outside this range (m) is not in metres on a board
#: (pixels, millimetres): it is scaled to WORD_WIDTH, its timing kept
BOARD_SIZES = (0.01, 0.3)
#: the fewest samples a demonstration needs (GeoGP's window + 5)
MIN_DEMO_SAMPLES = 15
#: the most a person's pen may move between two samples (m): past it the measured prompt is
#: too coarse for the takeover (a 14 cm letter: completed at 2.0 mm a sample at 4 cm/s, held at
#: 2.4 mm at 12 cm/s; docs/takeover.md)
MAX_STEP = 0.0022
#: the step a refused drawing is advised to sample at (m): a 14 cm letter at 12 cm/s completed
#: with 0.69 mm ink error at 1.2 mm a sample, and only just (0.93 mm, coverage 0.95) at 1.9
ADVISED_STEP = 0.0012
#: the fastest pen the arm was seen to keep up with (m/s; 15 cm/s was held, 1.1 mm RMS)
MAX_PEN_SPEED = 0.12


def file_demo(path, dt: float) -> np.ndarray:
    """A person's demonstration from a file, on the board (T, 2) in metres, every ``dt`` s.

    A ``.pt`` file is a GeoGP checkpoint: its demonstration as saved (a checkpoint keeps no
    rate: fit it at 1/``dt``). A ``.csv`` / ``.npy`` trajectory
    with times (:func:`~p2a.datasets.demos.load_trajectory`) is resampled at 1/``dt``; one
    without times is walked at ``WRITING_SPEED``. A drawing whose longest side is outside
    :data:`BOARD_SIZES` (pixels, say) is scaled to ``WORD_WIDTH`` about its centre, its
    timing kept (so its pen speed scales with it). ``ValueError`` for a 3-D file or one too
    short at this rate (it names the ``scenario.sample_dt`` that would do)."""
    from pathlib import Path

    from p2a.datasets.demos import load_trajectory, resample

    path = Path(path)
    if path.suffix.lower() == ".pt":
        from p2a.model.geogp import GeoGP

        demo = GeoGP.load(path).demo
    else:
        from p2a.datasets.demos import _read

        raw, times = _read(path, "s")
        if raw.shape[1] != 2:
            raise ValueError(f"{path}: a takeover on the board needs a planar (t,x,y) drawing, "
                             f"got {raw.shape[1]}-D")
        demo = raw if times is None else load_trajectory(path, rate=1.0 / dt)
        size = float(np.ptp(demo, axis=0).max())
        if not BOARD_SIZES[0] <= size <= BOARD_SIZES[1]:
            demo = (demo - (demo.min(axis=0) + demo.max(axis=0)) / 2) * (WORD_WIDTH / size)
        if times is None:
            demo = resample(demo, pen_speed=WRITING_SPEED, dt=dt)
    if demo.shape[1] != 2:
        raise ValueError(f"{path}: a takeover on the board needs a planar skill, got {demo.shape[1]}-D")
    if len(demo) < MIN_DEMO_SAMPLES:
        duration = (len(demo) - 1) * dt
        raise ValueError(f"{path}: {len(demo)} samples at scenario.sample_dt={dt:g} s, a skill needs "
                         f"{MIN_DEMO_SAMPLES}; sample faster (scenario.sample_dt="
                         f"{duration / (MIN_DEMO_SAMPLES - 1):.3g} or less)")
    _check_pace(path, demo, dt)
    return demo


def _check_pace(path, demo: np.ndarray, dt: float) -> None:
    """Refuse a drawing whose pen moves more than :data:`MAX_STEP` a sample (naming the
    ``scenario.sample_dt`` of :data:`ADVISED_STEP` a sample); warn above :data:`MAX_PEN_SPEED`."""
    import warnings

    step = float(np.median(np.linalg.norm(np.diff(demo, axis=0), axis=1)))
    speed = step / dt
    if step > MAX_STEP:
        raise ValueError(f"{path}: the pen moves {step * 1e3:.1f} mm a sample ({speed * 100:.0f} cm/s "
                         f"at scenario.sample_dt={dt:g} s), at most {MAX_STEP * 1e3:g} mm; sample "
                         f"faster (scenario.sample_dt={max(round(ADVISED_STEP / speed, 3), 0.001):g})")
    if speed > MAX_PEN_SPEED:
        warnings.warn(f"{path}: the pen moves at {speed * 100:.0f} cm/s; the arm has kept up with "
                      f"strokes up to {MAX_PEN_SPEED * 100:g} cm/s", stacklevel=3)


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
