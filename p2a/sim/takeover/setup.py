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

__all__ = ["Setup", "board_demo", "board_drawing", "is_drawing_file", "WORD_PREFIX",
           "similarity", "world_settings", "goal_settings", "build_model",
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


#: ``scenario.demo=strokes_<text>`` writes <text> in strokes, the pen lifted between them (i-dots,
#: t-crosses: :func:`p2a.datasets.compound_corpus.word_drawing`)
WORD_PREFIX = "strokes_"


def board_drawing(name: str, dt: float | None = None):
    """The demonstration ``name`` on the board, sampled every ``dt`` s: a
    :class:`~p2a.drawing.Drawing` of several strokes for a word in strokes
    (``strokes_<text>``, :data:`WORD_PREFIX`) or a drawing file (a ``.csv`` whose header has a
    ``stroke`` column, :func:`p2a.datasets.drawings.load_drawing`), else the (T, 2) of
    :func:`board_demo`. A drawing of one stroke is that stroke's (T, 2).

    >>> board_drawing("s").shape
    (168, 2)
    """
    from p2a.datasets.demos import DEFAULT_DT

    dt = DEFAULT_DT if dt is None else float(dt)
    if name.startswith(WORD_PREFIX):
        drawing = _word_in_strokes(name[len(WORD_PREFIX):], dt)
    elif is_drawing_file(name):
        drawing = _drawing_file(name, dt)
    else:
        return board_demo(name, dt)
    return drawing.strokes[0] if drawing.n_strokes == 1 else drawing


def is_drawing_file(name) -> bool:
    """Whether ``name`` is a ``.csv`` file whose header names a ``stroke`` column."""
    from pathlib import Path

    path = Path(str(name))
    if path.suffix.lower() != ".csv" or not path.is_file():
        return False
    with path.open(encoding="utf-8", errors="replace") as fh:
        header = fh.readline()
    return "stroke" in [c.strip().lower() for c in header.split(",")]


def _scaled(drawing, width: float = WORD_WIDTH):
    """``drawing`` centred on its bounding box and scaled so its larger side is ``width``."""
    from p2a.drawing import Drawing

    pts = drawing.points
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    side = float(np.max(hi - lo))
    if side <= 0:
        raise ValueError("the drawing does not move")
    centre = (lo + hi) / 2
    return Drawing([(s - centre) * (width / side) for s in drawing.strokes], drawing.gaps)


def _word_in_strokes(text: str, dt: float):
    """``text`` in strokes (:func:`~p2a.datasets.compound_corpus.word_drawing`), written
    ``WORD_WIDTH`` wide at ``WRITING_SPEED``."""
    from p2a.datasets import compound_corpus

    if not text.strip():
        raise ValueError(f"{WORD_PREFIX}{text}: name a word to write, e.g. {WORD_PREFIX}it")
    return compound_corpus.word_drawing(text, size=WORD_WIDTH, pen_speed=WRITING_SPEED,
                                        rate=1.0 / dt)


def _drawing_file(path, dt: float):
    """A person's drawing file (``t,x,y,stroke``) on the board in metres, every ``dt`` s; one
    whose longest side is outside :data:`BOARD_SIZES` is scaled to ``WORD_WIDTH``."""
    from p2a.datasets.drawings import load_drawing

    drawing = load_drawing(path, rate=1.0 / dt)
    if drawing.dim != 2:
        raise ValueError(f"{path}: a takeover on the board needs a planar drawing, got "
                         f"{drawing.dim}-D")
    size = float(np.ptp(drawing.points, axis=0).max())
    if not BOARD_SIZES[0] <= size <= BOARD_SIZES[1]:
        drawing = _scaled(drawing)
    if len(drawing) < MIN_DEMO_SAMPLES:
        raise ValueError(f"{path}: {len(drawing)} samples at scenario.sample_dt={dt:g} s, a "
                         f"skill needs {MIN_DEMO_SAMPLES}; sample faster")
    _check_pace(path, np.concatenate([s for s in drawing.strokes if len(s) > 1] or
                                     [drawing.points]), dt)
    return drawing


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


def similarity(points, scale=1.0, angle_deg=0.0, at=(0.0, 0.0)):
    """Rotate / scale ``points`` (T, 2) about their centroid and move the centroid to ``at``;
    a :class:`~p2a.drawing.Drawing` moves as one, about the centroid of all its samples.

    Example:
        >>> similarity([[0.0, 0.0], [2.0, 0.0]], scale=0.5, at=(1.0, 1.0)).tolist()
        [[0.5, 1.0], [1.5, 1.0]]
    """
    if hasattr(points, "strokes"):
        move = Similarity.about(points.points.mean(axis=0), scale, math.radians(angle_deg), at)
        return points.moved(move)
    P = np.asarray(points, float)
    return Similarity.about(P.mean(axis=0), scale, math.radians(angle_deg), at).apply(P)


@dataclass
class Setup:
    """A checked scenario: its settings, the world config, the goals, the model (built once,
    not fitted), the shapes on the board.

    ``demos``: name → (T, d) demonstration as placed on the board (a
    :class:`~p2a.drawing.Drawing` for one of several strokes); ``intended``: (K, d) the
    shape the operator means to draw (its strokes' samples, for a drawing); ``skill``: the
    name in ``demos`` it is a copy of; ``drawing``: the intended :class:`~p2a.drawing.Drawing`
    when it has several strokes (None: one stroke, ``intended`` is all of it).
    """

    name: str
    scenario: dict
    world: WorldConfig
    goals: Goals
    model: object
    demos: dict
    intended: np.ndarray
    skill: str
    drawing: object = None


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
