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
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf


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
