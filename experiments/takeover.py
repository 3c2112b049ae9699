"""The main job: a simulated Franka Panda takes over a skill from a prompt (headless).

    python -m experiments.takeover                    # passive takeover of the treble clef
    python -m experiments.takeover scenario=active    # drag, release, classify, complete
    python -m experiments.takeover scenario=spatial   # a 3-D skill in the air above the board
    python -m experiments.takeover sim.gui=true       # PyBullet window with live ink

Every setting is checked before anything is simulated (a bad one: one ``error:`` line, exit
status 2). Writes metrics.json (with ``outcome`` completed / held / aborted, ``reason`` and
the goals missed), takeover.png (and takeover.gif with video=true) and the resolved config
into the Hydra run directory; prints one line with the outcome. With learn=true a run the
operator finished themselves adds their trace as a rendition of the skill and saves the model
to learn_checkpoint (:mod:`p2a.sim.takeover.learn`); a run the robot completed adds nothing. Exit
status 0 for completed or held, 1 for aborted. The run's log, takeover.log beside them,
holds the resolved scenario, the phases (model fitted, takeover fired, prediction), the
outcome line and where the outputs went; ``--help`` lists the scenarios and every setting.
"""

from __future__ import annotations

import copy
import json
import logging
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import MISSING, DictConfig, OmegaConf

from p2a.sim.scenarios.registry import get, help_text, store_schemas
from p2a.sim.takeover.settings import boolean, number, rules_of, setting, text, vector
from p2a.sim.takeover.setup import TAKEOVER_MODEL


@dataclass
class TakeoverApp:
    """The app's own settings and their defaults (the scenario, world, goals and model are
    their own groups): a GIF of the arm (``video``, a frame every ``video_every`` s at
    ``video_size`` pixels, into ``video_file``), the board's ``picture``, and ``learn``: a
    run the operator finished themselves adds their trace as a rendition of the skill, saved
    to ``learn_checkpoint`` (relative to the run directory).

    >>> TakeoverApp().picture, rules_of(TakeoverApp)["video_every"](0)
    ('takeover.png', 'must be > 0')
    """

    # the two switches are untyped for Hydra, so that ``learn=maybe`` meets its rule and gets
    # the app's one-line error rather than a composition traceback
    video: Any = setting(False, boolean)
    video_every: float = setting(0.1, number(0, lo_open=True))
    video_size: list[int] = setting([320, 240], vector(2, number(16)))
    video_file: str = setting("takeover.gif", text)
    picture: str = setting("takeover.png", text)
    learn: Any = setting(False, boolean)
    learn_checkpoint: str = setting("learned.pt", text)
    # the groups, typed by their own schemas (conf/takeover.yaml's defaults list)
    sim: Any = MISSING
    scenario: Any = MISSING
    goals: Any = MISSING
    # a GeoGP preset name or field dict (p2a.GeoGP.from_config)
    model: Any = field(default_factory=lambda: copy.deepcopy(TAKEOVER_MODEL))


store_schemas()   # the typed schemas that conf/takeover.yaml and its groups list in their defaults
ConfigStore.instance().store(name="takeover_schema", node=TakeoverApp)
# --help lists the registered scenarios (conf/hydra/help/takeover.yaml: ${takeover_scenarios:})
OmegaConf.register_new_resolver("takeover_scenarios", help_text, replace=True)

log = logging.getLogger(__name__)   # Hydra's job logger: takeover.log in the run directory

#: exit status per outcome
EXIT = {"completed": 0, "held": 0, "aborted": 1}


def _jsonable(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if hasattr(v, "item") and getattr(v, "ndim", 1) == 0:   # NumPy scalars
        return _jsonable(v.item())
    return v


def _settings(cfg: DictConfig) -> dict:
    """The app's settings, every value checked once and the model built once
    (:meth:`~p2a.sim.scenarios.base.Scenario.prepare`; ``SettingError``): the app's own
    (plain), the scenario, and its prepared :class:`~p2a.sim.takeover.setup.Setup`."""
    from p2a.sim.takeover.settings import check

    c = OmegaConf.to_container(cfg, resolve=True)
    app = {k: v for k, v in c.items() if k not in ("scenario", "sim", "model", "goals")}
    check(app, {**rules_of(TakeoverApp), "hydra": None}, "")
    scenario = get(c["scenario"].get("name", "passive"))
    world = OmegaConf.to_object(cfg.sim) if OmegaConf.is_config(cfg.sim) else c["sim"]
    setup = scenario.prepare(c["scenario"], world, c.get("goals"), c.get("model"))
    return dict(app=app, scenario=scenario, setup=setup, model=c.get("model"))


def _learn_path(app: dict, out: Path) -> Path:
    """Where a learned model goes: ``learn_checkpoint``, relative to the run directory."""
    from p2a.sim.takeover.settings import SettingError

    path = out / app["learn_checkpoint"]
    if path.is_dir():
        raise SettingError("learn_checkpoint", app["learn_checkpoint"], "is a folder, not a file")
    return path


def console_line(name: str, m: dict) -> str:
    """One line: outcome, reason, goals missed, then the measurements."""
    def f(k, fmt="{:.2f}"):
        return "n/a" if m.get(k) is None else fmt.format(m[k])

    line = f"{name}: {m['outcome']} — {m['reason']}"
    missed = m.get("goals_missed") or []
    if missed and "missed:" not in m["reason"]:
        line += " | missed: " + "; ".join(missed)
    drawn = ("ink", "ink_error_mm", "ink_coverage") if "ink_error_mm" in m else (
        "path", "path_error_mm", "path_coverage")
    line += (f" | {drawn[0]} {f(drawn[1])} mm, coverage {f(drawn[2])} | tracking "
             f"{f('tracking_rms_mm')} mm RMS | takeover {f('takeover_latency_ms', '{:.0f}')} ms"
             f" | RTF {f('real_time_factor', '{:.1f}')} | torque {f('max_torque_ratio')} of limit")
    if m.get("false_alarms"):
        line += f" | watchdog false alarms {m['false_alarms']}"
    if m.get("packets_rejected"):
        line += f" | rejected {m['packets_rejected']} bad packets"
    if m.get("skill"):
        line += " | skill " + m["skill"] + ", probabilities_at_commit " + json.dumps(
            {k: round(v, 3) for k, v in m["probabilities_at_commit"].items()})
    if m.get("learned_rendition"):
        line += f" | learned rendition {m['renditions']} of {m['learned_skill']}"
    elif "learn_reason" in m:
        line += f" | nothing learned: {m['learn_reason']}"
    return line


def _num(v, fmt="{:.2f}") -> str:
    return "n/a" if v is None else fmt.format(v)


def log_phases(m: dict) -> None:
    """The run's phases, from its metrics, into the job log: the model, the takeover, the
    prediction and what the arm did with it."""
    if "model_fit_s" in m:
        log.info("model ready: %s s (fitted, or loaded from scenario.checkpoint)",
                 _num(m["model_fit_s"]))
    if "release_time_s" in m:       # a drag and release (the active scenario)
        log.info("operator released at %s s (detected %s ms later) after %s prompt samples, "
                 "%d keep-drawing request(s); library committed to %s at %s of the skill",
                 _num(m.get("release_time_s")), _num(m.get("release_detection_ms"), "{:.0f}"),
                 m.get("prompt_samples"), m.get("keep_drawing", 0), m.get("skill_at_commit"),
                 _num(m.get("prompt_fraction_at_commit")))
    elif "takeover_true" in m:
        log.info("watchdog fired: takeover %s (link cut at %s s), %s ms after the cut",
                 "true" if m["takeover_true"] else "false alarm", _num(m.get("cut_time_s"), "{:.3f}"),
                 _num(m.get("watchdog_delay_ms"), "{:.0f}"))
    if m.get("takeover_latency_ms") is not None:
        log.info("takeover fired: first autonomous motion %s ms after it",
                 _num(m["takeover_latency_ms"], "{:.0f}"))
    if "prediction_samples" in m:
        probs = {k: round(v, 3) for k, v in (m.get("probabilities_at_commit") or {}).items()}
        skill = (f"skill {m['skill']}, probabilities_at_commit {json.dumps(probs)}; "
                 if m.get("skill") else "")
        log.info("prediction: %s%d samples (%s) in %s ms, planned in %s ms; alignment misfit %s, "
                 "tube calibration %s; gate slowed %s and cut %s samples%s", skill,
                 m["prediction_samples"], m.get("prediction_stop_reason"),
                 _num(m.get("predict_ms"), "{:.1f}"), _num(m.get("plan_ms"), "{:.1f}"),
                 _num(m.get("alignment_misfit"), "{:.4f}"), m.get("tube_calibration", "n/a"),
                 m.get("gate_slowed", 0), m.get("gate_cut", 0),
                 f" ({m['gate_reason']})" if m.get("gate_reason") else "")
    else:
        log.info("no prediction was sent to the arm")
    log.info("executed %s samples, stop: %s; sim %s s in %s s wall", m.get("executed_samples", 0),
             m.get("stop_reason"), _num(m.get("sim_time_s")), _num(m.get("wall_time_s")))


def run(cfg: DictConfig, out: Path):
    """Check the settings, run the scenario, write its files into ``out``; returns the
    :class:`~p2a.sim.takeover.report.TakeoverResult`. Raises ``SettingError`` before any simulation."""
    s = _settings(cfg)      # before the simulator and the plots are imported: bad input fails fast
    from p2a.atomic import atomic_open
    from p2a.sim.physics.render import Video
    from p2a.sim.takeover.learn import learn_from_run

    app, scenario, setup = s["app"], s["scenario"], s["setup"]
    log.info("scenario %s, resolved:\n%s", scenario.name,
             OmegaConf.to_yaml(setup.scenario).rstrip())
    log.info("model: %s", s["model"])
    learn_path = _learn_path(app, out) if app["learn"] else None
    out.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, out / "config.yaml", resolve=True)
    video = Video(app["video_every"], app["video_size"]) if app["video"] else None
    result = scenario.run(setup, frame_hook=video)
    result.metrics["learned_rendition"] = False
    if learn_path is not None:
        result.metrics.update(learn_from_run(result, learn_path))
    metrics = _jsonable(result.metrics)
    with atomic_open(out / "metrics.json") as fh:
        fh.write(json.dumps(metrics, indent=2).encode())
    scenario.picture(out / app["picture"], result)
    if video is not None and video.frames:
        video.save(out / app["video_file"])
    result.metrics = metrics
    log_phases(metrics)
    return result


@hydra.main(config_path="../conf", config_name="takeover", version_base=None)
def main(cfg: DictConfig) -> float | None:
    from p2a.sim.takeover.settings import SettingError

    out = Path(HydraConfig.get().runtime.output_dir)
    try:
        result = run(cfg, out)
    except SettingError as e:
        log.error("error: %s", e)
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    m = result.metrics
    line = console_line(m["scenario"], m)
    print(line)
    print(f"outputs: {out}")
    log.info("outcome: %s", line)
    log.info("outputs: %s (%s)", out, ", ".join(sorted(p.name for p in out.iterdir()
                                                     if p.is_file() and p.suffix != ".log")))
    if EXIT[m["outcome"]]:
        sys.exit(EXIT[m["outcome"]])
    return m.get("ink_error_mm", m.get("path_error_mm"))


if __name__ == "__main__":
    main()
