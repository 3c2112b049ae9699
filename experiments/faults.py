"""The fault matrix: seeded takeover runs under faults; each must end in a true outcome.

    python -m experiments.faults                 # the matrix (full takeover runs)
    python -m experiments.faults quick=true      # short shapes, a subset of the cases
    python -m experiments.faults mode=link       # watchdog false alarms, channel only

``mode=matrix`` runs every case of the matrix (:func:`_cases`) (link loss / latency / jitter, early,
late and no cut, a dead link, an off-board and an unreachable shape, joint-sensor noise, a
short drag, a checkpoint cut mid-write, a stream with NaN packets) and writes faults.csv and
faults.md: scenario, outcome, reason, ink, coverage, tracking, saturation, and whether the
outcome is one of the case's true ones (``true``) and honest (``honest``: never
``completed`` while a goal is missed). ``mode=link`` runs the passive link alone (no physics)
for ``link.runs`` seeds per level and writes link.csv and link.md: how many runs had a false
alarm, the detection delay after the cut, the timeout learnt.
"""

from __future__ import annotations

import copy
import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from p2a.sim.takeover.setup import TAKEOVER_MODEL


def _cases() -> dict:
    """The matrix. A case: ``scenario`` (passive | active), ``set`` (scenario overrides),
    ``sim`` (world overrides), ``fault`` (corrupt_checkpoint: the skill is loaded from a
    checkpoint cut mid-write), ``expect`` (the outcomes that are true for it), ``stop`` (the
    stop reasons that are, if given), ``quick`` (what replaces ``set`` with quick=true, where
    the short shape needs other numbers)."""
    return {
        "nominal": {"scenario": "passive", "expect": ["completed"]},
        "nominal_active": {"scenario": "active", "expect": ["completed"]},
        # 20 % loss: the pen lags the lost commands, bending the prompt by up to 0.7 mm at
        # the cut, and the continuation drifts from it (docs/faults.md): completing is not
        # guaranteed
        "loss_20": {"scenario": "passive",
                    "set": {"channel": {"loss": 0.2, "latency": 0.1, "jitter": 0.05}},
                    "expect": ["completed", "held"]},
        "loss_40_latency_300ms": {"scenario": "passive",
                                  "set": {"channel": {"loss": 0.4, "latency": 0.3, "jitter": 0.1}},
                                  "expect": ["completed", "held"]},
        "early_cut": {"scenario": "passive", "set": {"cut_fraction": 0.15},
                      "expect": ["completed", "held"]},
        "late_cut": {"scenario": "passive", "set": {"cut_fraction": 0.8},
                     "expect": ["completed", "held"]},
        "no_cut": {"scenario": "passive", "set": {"cut_fraction": None}, "expect": ["completed"],
                   "stop": ["operator finished"]},
        "dead_link": {"scenario": "passive", "set": {"cut_fraction": 0.0}, "expect": ["held"],
                      "stop": ["hold: link dead"]},
        "off_board": {"scenario": "passive", "set": {"intended": {"scale": 2.0, "at": [0.2, 0.08]}},
                      "expect": ["held"], "stop": ["off_board", "refused"],
                      "quick": {"intended": {"scale": 1.5, "angle_deg": 90.0, "at": [0.25, 0.0]}}},
        "unreachable": {"scenario": "passive", "sim": {"board": {"size": [0.8, 1.0]}},
                        "set": {"intended": {"scale": 2.2, "angle_deg": 180.0, "at": [0.0, -0.2]}},
                        "expect": ["held"],
                        "stop": ["unreachable", "singular", "joint_limit", "refused"],
                        "quick": {"intended": {"scale": 2.2, "angle_deg": 0.0, "at": [0.2, -0.2]}}},
        "joint_noise_3mrad": {"scenario": "passive", "sim": {"robot": {"joint_noise": 0.003}},
                              "expect": ["completed", "held"]},
        "short_drag": {"scenario": "active", "set": {"release_fraction": 0.1}, "expect": ["held"]},
        "corrupt_checkpoint": {"scenario": "passive", "fault": "corrupt_checkpoint",
                               "expect": ["aborted"], "stop": ["aborted"]},
        "nan_stream": {"scenario": "passive", "set": {"channel": {"corrupt": 0.1}},
                       "expect": ["completed", "held"],
                       "quick": {"channel": {"corrupt": 0.1}, "truncate": 10}},
    }


def _levels() -> list[dict]:
    return [{"loss": 0.0, "latency": 0.05, "jitter": 0.0},
            {"loss": 0.05, "latency": 0.05, "jitter": 0.01},
            {"loss": 0.05, "latency": 0.05, "jitter": 0.1},
            {"loss": 0.2, "latency": 0.1, "jitter": 0.05},
            {"loss": 0.4, "latency": 0.3, "jitter": 0.1}]


@dataclass
class LinkTable:
    """mode=link: the passive link alone, no physics: ``runs`` seeds per channel level, cut at
    ``cut_fraction`` of the default passive drawing time; ``commit_delay`` (s) from a firing
    to the takeover's commit (prediction + reach check); ``watchdogs``: adaptive (the
    scenario's watchdog) and fixed (its timeout, not learnt)."""

    runs: int = 200
    cut_fraction: float = 0.4
    commit_delay: float = 0.03
    watchdogs: list[str] = field(default_factory=lambda: ["adaptive", "fixed"])
    levels: list[Any] = field(default_factory=_levels)


@dataclass
class FaultsApp:
    """experiments.faults's settings: ``mode`` matrix | link; ``quick``: short shapes and
    ``quick_cases`` only, each case under ``quick_set`` (per scenario) and ``quick_sim``;
    ``model``: a GeoGP preset name or field dict (the takeover's); ``goals`` and ``sim``:
    overrides of the takeover goals and of the world for every case; ``seed``: the channel and
    joint-noise seed of every case; ``cases``: the matrix (:func:`_cases`)."""

    mode: str = "matrix"
    quick: bool = False
    model: Any = field(default_factory=lambda: copy.deepcopy(TAKEOVER_MODEL))
    goals: dict[str, Any] = field(default_factory=dict)
    sim: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    cases: dict[str, Any] = field(default_factory=_cases)
    quick_cases: list[str] = field(default_factory=lambda: [
        "nominal", "dead_link", "off_board", "corrupt_checkpoint", "nan_stream"])
    quick_set: dict[str, Any] = field(default_factory=lambda: {
        "passive": {"demo": "alpha", "draw_demo": False, "cut_fraction": 0.6}, "active": {}})
    quick_sim: dict[str, Any] = field(default_factory=lambda: {"controller": {"backend": "numpy"}})
    link: LinkTable = field(default_factory=LinkTable)


ConfigStore.instance().store(name="faults_schema", node=FaultsApp)

COLUMNS = ["scenario", "outcome", "reason", "ink_mm", "coverage", "tracking_mm", "saturation",
           "rejected", "expected", "true", "honest"]


def _merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in (b or {}).items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def corrupt_checkpoint(path: Path, scenario: dict, model) -> Path:
    """A GeoGP checkpoint of the case's skill, then cut to half its bytes: what a writer that
    crashed mid-write without the atomic rename would leave."""
    from p2a.sim.scenarios.registry import get

    setup = get("passive").prepare(scenario, model=model)
    setup.model.fit(setup.demos["demo"]).save(path)
    data = path.read_bytes()
    with open(path, "wb") as fh:
        fh.write(data[: len(data) // 2])
    return path


def _case_settings(name: str, case: dict, cfg: dict, out: Path) -> tuple[str, dict, dict]:
    from p2a.sim.scenarios.registry import get

    kind = case.get("scenario", "passive")
    quick = cfg["quick"]
    scenario = _merge(cfg["quick_set"].get(kind, {}) if quick else {},
                      case.get("quick", case.get("set")) if quick else case.get("set"))
    sim = _merge(_merge(cfg["sim"], cfg["quick_sim"] if quick else {}), case.get("sim"))
    seed = int(cfg["seed"])
    if "channel" in get(kind).settings():        # a teleoperated scenario: seed its channel
        scenario = _merge({"channel": {"seed": seed}}, scenario)
    sim = _merge({"robot": {"seed": seed}}, sim)
    if case.get("fault") == "corrupt_checkpoint":
        path = corrupt_checkpoint(out / f"{name}.pt", scenario, cfg["model"])
        scenario = dict(scenario, checkpoint=str(path))
    elif case.get("fault"):
        raise ValueError(f"cases.{name}.fault={case['fault']} is not a known fault")
    return kind, scenario, sim


def _honest(m: dict, goals) -> bool:
    """Never completed while a goal is missed, checked again from the numbers."""
    if m["outcome"] != "completed":
        return True
    g = goals
    bad = [(g.ink_error_mm, m.get("ink_error_mm")), (g.tracking_rms_mm, m.get("tracking_rms_mm")),
           (g.takeover_latency_ms, m.get("takeover_latency_ms"))]
    if any(lim is not None and v is not None and not v <= lim for lim, v in bad):
        return False
    return g.ink_coverage is None or m["ink_coverage"] >= g.ink_coverage


def run_case(name: str, case: dict, cfg: dict, out: Path) -> dict:
    """One row of the matrix."""
    from p2a.sim.scenarios.registry import get
    from p2a.sim.takeover.outcome import Goals

    kind, scenario, sim = _case_settings(name, case, cfg, out)
    m = get(kind)(scenario, sim=sim, model=cfg["model"], goals=cfg["goals"]).metrics
    goals = Goals.from_config(m["goals"])
    expected = list(case.get("expect", []))
    stops = case.get("stop")
    true = m["outcome"] in expected and (not stops or m["stop_reason"] in stops)
    sat = (f"{m['saturated_steps']} steps, max {m['max_torque_ratio']:.2f}x"
           if m.get("saturated_steps") is not None else "-")
    return dict(scenario=name, outcome=m["outcome"], reason=m["reason"],
                ink_mm=m.get("ink_error_mm"), coverage=m.get("ink_coverage"),
                tracking_mm=m.get("tracking_rms_mm"), saturation=sat,
                rejected=m.get("packets_rejected"), expected="/".join(expected),
                true=bool(true), honest=_honest(m, goals), stop_reason=m["stop_reason"])


def _cell(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float):
        return f"{v:.2f}"
    return str(v).replace("|", "/")


def markdown(rows: list[dict], columns: list[str]) -> str:
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_cell(r.get(c)) for c in columns) + " |" for r in rows]
    return "\n".join(lines)


def _write(out: Path, stem: str, rows: list[dict], columns: list[str]) -> str:
    from p2a.atomic import atomic_open

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    w.writerows([[r.get(c) for c in columns] for r in rows])
    with atomic_open(out / f"{stem}.csv") as fh:
        fh.write(buf.getvalue().encode())
    md = markdown(rows, columns)
    with atomic_open(out / f"{stem}.md") as fh:
        fh.write((md + "\n").encode())
    return md


def matrix(cfg: dict, out: Path) -> list[dict]:
    names = list(cfg["quick_cases"]) if cfg["quick"] else list(cfg["cases"])
    unknown = [n for n in names if n not in cfg["cases"]]
    if unknown:
        raise ValueError(f"quick_cases names unknown cases {unknown}")
    rows = [run_case(n, cfg["cases"][n], cfg, out) for n in names]
    print(_write(out, "faults", rows, COLUMNS))
    return rows


def link_table(cfg: dict, out: Path) -> list[dict]:
    """False alarms of the passive link's watchdog without physics, ``runs`` seeds a level."""
    from p2a.sim.network.link import simulate_link
    from p2a.sim.network.teleop import TeleOperator
    from p2a.sim.scenarios.registry import get

    lk = cfg["link"]
    setup = get("passive").prepare()
    sc = setup.scenario
    duration = TeleOperator(setup.intended, dt=sc["sample_dt"], **sc["operator"]).duration
    cut = lk["cut_fraction"] * duration
    rows = []
    for level in lk["levels"]:
        for kind in lk["watchdogs"]:
            dog = dict(sc["watchdog"], adaptive=kind == "adaptive")
            runs = [simulate_link(duration, cut, sc["sample_dt"],
                                  dict(level, seed=int(cfg["seed"]) + i), dog, lk["commit_delay"])
                    for i in range(int(lk["runs"]))]
            delays = [r.detection_delay for r in runs if r.detection_delay is not None]
            timeouts = [r.timeout_at_fire for r in runs if r.timeout_at_fire is not None]
            fa = sum(r.false_alarms > 0 for r in runs)
            rows.append(dict(
                loss=level["loss"], latency_s=level["latency"], jitter_s=level["jitter"],
                watchdog=kind, runs=len(runs), false_alarm_runs=fa,
                false_alarm_rate=f"{100 * fa / len(runs):.1f} %",
                false_takeovers=sum(r.fired_at is not None and not r.takeover_true for r in runs),
                recovered=sum(r.recovered for r in runs),
                delay_median_ms=1e3 * float(np.median(delays)) if delays else None,
                delay_max_ms=1e3 * max(delays) if delays else None,
                timeout_median_ms=1e3 * float(np.median(timeouts)) if timeouts else None))
    columns = list(rows[0])
    print(f"passive link, {duration:.1f} s of drawing, cut at {cut:.1f} s, {lk['runs']} seeds")
    print(_write(out, "link", rows, columns))
    return rows


def run(cfg: DictConfig, out: Path) -> list[dict]:
    """Run the matrix or the link table into ``out``; returns the rows."""
    c = OmegaConf.to_container(cfg, resolve=True)
    out.mkdir(parents=True, exist_ok=True)
    OmegaConf.save(cfg, out / "config.yaml", resolve=True)
    if c["mode"] == "matrix":
        return matrix(c, out)
    if c["mode"] == "link":
        return link_table(c, out)
    raise ValueError(f"mode={c['mode']} must be one of matrix, link")


@hydra.main(config_path="../conf", config_name="faults", version_base=None)
def main(cfg: DictConfig) -> None:
    import sys

    out = Path(HydraConfig.get().runtime.output_dir)
    try:
        rows = run(cfg, out)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    print(f"outputs: {out}")
    if cfg.mode == "matrix" and not all(r["true"] and r["honest"] for r in rows):
        sys.exit(1)


if __name__ == "__main__":
    main()
