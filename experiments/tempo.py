"""Prompts drawn faster or slower than the demonstration: does the continuation hold?

    python -m experiments.tempo              # the LASA test half (single-shape sets)
    python -m experiments.tempo half=dev

For each method (``conf/tempo.yaml``): per pace ``rate`` (the prompt drawn that many times
as fast as the target, at the same sampling rate), the median shape error, the share of
prompts whose shape error exceeds ``failed_above``, and, for GeoGP methods, top-1 of a
library of the 26 single-shape skills built with the same settings (``classify: false``
skips it). Writes ``tempo.json`` into the run dir and prints markdown tables.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from p2a.config import checked
from p2a.model.presets import PRESETS
from p2a.predictors.base import REPLAY_SETTINGS


def _methods() -> dict:
    """Name -> GeoGP settings (p2a.GeoGP.from_config), or a ``_target_`` node: GeoGP(); the
    default's tempo prior before it admitted other paces; the replay with the same alignment."""
    prior = PRESETS["default"]["alignment"]
    return {"default": {},
            "tempo_1.5": {"alignment": {k: prior[k] for k in ("name", "pace_range",
                                                                "pace_weight")}},
            "replay": {"_target_": "p2a.ProcrustesReplay", **REPLAY_SETTINGS}}


@dataclass
class TempoApp:
    """experiments.tempo's settings. ``rates``: prompts redrawn this many times as fast;
    ``max_targets``: the other demonstrations used per shape (None: all); ``classify``: also top-1 of a
    26-skill library built with each GeoGP method; ``failed_above``: a prompt whose shape
    error exceeds this counts as failed."""

    half: str = "test"
    rates: list[float] = field(default_factory=lambda: [0.33, 0.5, 0.67, 1.0, 1.5, 2.0, 3.0])
    fraction: float = 0.5
    jitter: float = 0.0005
    seed: int = 0
    max_targets: int | None = None
    classify: bool = True
    failed_above: float = 0.3
    methods: dict[str, Any] = field(default_factory=_methods)

    def __post_init__(self):
        if self.half not in ("dev", "test"):
            raise ValueError(f"half must be 'dev' or 'test', got {self.half!r}")
        if not self.rates or not all(np.isfinite(r) and r > 0 for r in self.rates):
            raise ValueError(f"rates must be paces > 0, got {list(self.rates)!r}")


ConfigStore.instance().store(name="tempo_schema", node=TempoApp)


def summarise(rows: list[dict], rates, failed_above: float) -> dict:
    """Per rate: median shape error, share failed (shape error > ``failed_above``), and
    top-1 where the rows have it."""
    out = {"prompts_per_rate": len(rows) // max(len(rates), 1), "median": {}, "failed": {}}
    for r in rates:
        err = [row["shape_error"] for row in rows if row["rate"] == r]
        out["median"][f"{r:g}"] = float(np.median(err))
        out["failed"][f"{r:g}"] = float(np.mean(np.asarray(err) > failed_above))
    if rows and "top1" in rows[0]:
        out["top1"] = {f"{r:g}": float(np.mean([row["top1"] for row in rows if row["rate"] == r]))
                       for r in rates}
    return out


def _table(title: str, out: dict, key: str, rates) -> list[str]:
    lines = [f"{title}:", "| method | " + " | ".join(f"×{r:g}" for r in rates) + " |",
             "|---" * (len(rates) + 1) + "|"]
    for name, m in out.items():
        if key in m:
            lines.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in m[key].values()) + " |")
    return lines


@hydra.main(config_path="../conf", config_name="tempo", version_base=None)
def main(cfg: DictConfig) -> None:
    from hydra.utils import instantiate

    from p2a import GeoGP, SkillLibrary
    from p2a.bench.cases import skill_library_demos
    from p2a.bench.tempo import tempo_rows
    from p2a.datasets import lasa

    checked(cfg)
    rates = [float(r) for r in cfg.rates]
    single = [n for n in lasa.shape_names() if not n.startswith(lasa.MIXED_PREFIX)]
    shapes = [n for n in lasa.split_halves()[cfg.half] if n in single]
    demos = skill_library_demos() if cfg.classify else {}
    out = {}
    for name, spec in OmegaConf.to_container(cfg.methods, resolve=True).items():
        peer = "_target_" in spec
        library = None
        if cfg.classify and not peer:
            library = SkillLibrary(model=spec)
            for shape in single:
                library.add(shape, demos[shape])
        make = (lambda spec=spec: instantiate(spec)) if peer else (lambda spec=spec: GeoGP(spec))
        rows = tempo_rows(make, shapes, rates, float(cfg.fraction), float(cfg.jitter),
                          int(cfg.seed), max_targets=cfg.max_targets, library=library)
        out[name] = summarise(rows, rates, float(cfg.failed_above))
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    (run_dir / "tempo.json").write_text(json.dumps(out, indent=1))
    n = next(iter(out.values()))["prompts_per_rate"] if out else 0
    print(f"LASA {cfg.half} half, {len(shapes)} single-shape sets, {n} prompts per pace, cut at "
          f"{cfg.fraction:g} of the arc length, {cfg.jitter * 1e3:g} mm jitter")
    print("\n".join(_table("median shape error", out, "median", rates)))
    print("\n".join(_table(f"share with shape error > {cfg.failed_above:g}", out, "failed", rates)))
    if cfg.classify:
        print("\n".join(_table(f"top-1 of a library of the {len(single)} single-shape skills",
                               out, "top1", rates)))
    print(f"outputs: {run_dir}")


if __name__ == "__main__":
    main()
