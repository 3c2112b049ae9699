"""Mid-skill prompts: how much worse than a prefix prompt of the same length?

    python -m experiments.mid_skill              # the LASA test half (single-shape sets)
    python -m experiments.mid_skill half=dev

For each method (``conf/mid_skill.yaml``): median shape error at each prompt start, the pooled
median of the starts > 0 and its ratio to the prefix prompts' median, measured in the same
run. Writes ``mid_skill.json`` into the run dir and prints a markdown table.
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
    return {"median_by_start": med, "mid_pooled": pooled,
            "ratio_to_prefix": pooled / med["0"] if "0" in med else float("nan"),
            "prompts_per_start": len(rows) // max(len(starts), 1)}


@hydra.main(config_path="../conf", config_name="mid_skill", version_base=None)
def main(cfg: DictConfig) -> None:
    from p2a import GeoGP
    from p2a.bench import lasa
    from p2a.bench.mid_skill import mid_skill_rows

    shapes = [n for n in lasa.split_halves()[cfg.half] if not n.startswith(lasa.MIXED_PREFIX)]
    starts = [float(s) for s in cfg.starts]
    out, lines = {}, ["| method | " + " | ".join(f"start {s:g}" for s in starts)
                      + " | starts > 0 pooled | ratio to prefix |", "|---" * (len(starts) + 3) + "|"]
    for name, spec in OmegaConf.to_container(cfg.methods, resolve=True).items():
        rows = mid_skill_rows(lambda spec=spec: GeoGP(spec), shapes, starts, float(cfg.length),
                              int(cfg.seed), max_targets=cfg.max_targets)
        out[name] = summarise(rows, starts)
        m = out[name]
        lines.append(f"| {name} | " + " | ".join(f"{v:.3f}" for v in m["median_by_start"].values())
                     + f" | {m['mid_pooled']:.3f} | {m['ratio_to_prefix']:.2f} |")
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    (run_dir / "mid_skill.json").write_text(json.dumps(out, indent=1))
    print(f"LASA {cfg.half} half, {len(shapes)} single-shape sets, prompts of {cfg.length:g} of "
          f"the arc length, median shape error:")
    print("\n".join(lines))
    print(f"outputs: {run_dir}")


if __name__ == "__main__":
    main()
