"""Mid-skill prompts: how much worse than a prefix prompt of the same length?

    python -m experiments.mid_skill              # the LASA test half (single-shape sets)
    python -m experiments.mid_skill half=dev

For each method (``conf/mid_skill.yaml``): median shape error at each prompt start, the pooled
median of the starts > 0 and its ratio to the prefix prompts' median, measured in the same
run; and top-1 at each start of a library of the 26 single-shape skills built with the same
settings (``classify: false`` skips it). Writes ``mid_skill.json`` into the run dir and
prints markdown tables.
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

from p2a.model.presets import PRESETS


def _methods() -> dict:
    """Name -> GeoGP settings (p2a.GeoGP.from_config): GeoGP() (prefixes only); GeoGP("segments")
    (coarse to fine, the 2 best skills refined); the same with a start prior for ranking skills
    (ProcrustesAlignment's start_factor); the exhaustive segment search."""
    segments = PRESETS["segments"]["alignment"]
    exhaustive = {k: segments[k] for k in ("name", "pace_range", "pace_weight", "segments")}
    return {"prefix_only": {},
            "segments": {"preset": "segments"},
            "segments_start_prior": {"preset": "segments", "alignment": {
                "name": "procrustes", **{k: segments[k] for k in (
                    "pace_range", "pace_weight", "segments", "coarse_points", "start_stride",
                    "refine_top")}, "start_factor": 2.0}},
            "segments_exhaustive": {"alignment": exhaustive}}


@dataclass
class MidSkillApp:
    """experiments.mid_skill's settings. ``starts``: where the prompts start (fractions of the
    skill); ``length``: their length; ``max_targets``: the other demonstrations used per shape (None:
    all); ``classify``: also top-1 of a 26-skill library built with each method's settings."""

    half: str = "test"
    starts: list[float] = field(default_factory=lambda: [0.0, 0.1, 0.25, 0.4])
    length: float = 0.35
    seed: int = 0
    max_targets: int | None = None
    classify: bool = True
    methods: dict[str, Any] = field(default_factory=_methods)


ConfigStore.instance().store(name="mid_skill_schema", node=MidSkillApp)


def summarise(rows: list[dict], starts) -> dict:
    med = {f"{s:g}": float(np.median([r["shape_error"] for r in rows if r["start"] == s]))
           for s in starts}
    mid = [r["shape_error"] for r in rows if r["start"] > 0]
    pooled = float(np.median(mid)) if mid else float("nan")
    out = {"median_by_start": med, "mid_pooled": pooled,
           "ratio_to_prefix": pooled / med["0"] if "0" in med else float("nan"),
           "prompts_per_start": len(rows) // max(len(starts), 1)}
    if rows and "top1" in rows[0]:
        out["top1_by_start"] = {f"{s:g}": float(np.mean([r["top1"] for r in rows if r["start"] == s]))
                                for s in starts}
    return out


@hydra.main(config_path="../conf", config_name="mid_skill", version_base=None)
def main(cfg: DictConfig) -> None:
    from p2a import GeoGP, SkillLibrary
    from p2a.bench.cases import skill_library_demos
    from p2a.bench.mid_skill import mid_skill_rows
    from p2a.datasets import lasa

    single = [n for n in lasa.shape_names() if not n.startswith(lasa.MIXED_PREFIX)]
    shapes = [n for n in lasa.split_halves()[cfg.half] if n in single]
    starts = [float(s) for s in cfg.starts]
    head = "| method | " + " | ".join(f"start {s:g}" for s in starts)
    out, lines = {}, [head + " | starts > 0 pooled | ratio to prefix |", "|---" * (len(starts) + 3) + "|"]
    top1 = [head + " |", "|---" * (len(starts) + 1) + "|"]
    demos = skill_library_demos() if cfg.classify else {}
    for name, spec in OmegaConf.to_container(cfg.methods, resolve=True).items():
        library = None
        if cfg.classify:
            library = SkillLibrary(model=spec)
            for shape in single:
                library.add(shape, demos[shape])
        rows = mid_skill_rows(lambda spec=spec: GeoGP(spec), shapes, starts, float(cfg.length),
                              int(cfg.seed), max_targets=cfg.max_targets, library=library)
        out[name] = summarise(rows, starts)
        m = out[name]
        lines.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in m["median_by_start"].values())
                     + f" | {m['mid_pooled']:.3f} | {m['ratio_to_prefix']:.2f} |")
        if "top1_by_start" in m:
            top1.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in m["top1_by_start"].values())
                        + " |")
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    (run_dir / "mid_skill.json").write_text(json.dumps(out, indent=1))
    print(f"LASA {cfg.half} half, {len(shapes)} single-shape sets, prompts of {cfg.length:g} of "
          f"the arc length, median shape error:")
    print("\n".join(lines))
    if cfg.classify:
        print(f"top-1 of a library of the {len(single)} single-shape skills:")
        print("\n".join(top1))
    print(f"outputs: {run_dir}")


if __name__ == "__main__":
    main()
