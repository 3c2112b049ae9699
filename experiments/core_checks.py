"""The core library's headline numbers, measured (issue 2):

* self-consistency: a moved, rotated, scaled exact prefix of each bundled demo (GeoGP default
  preset) -> shape error of the continuation (÷ its path length), and the stop's offset;
* the paper's claim: GeoGP vs the Cartesian ("exact") GP under translation, rotation and
  scaling, both given the true horizon (mean distance to the truth).

    python -m experiments.core_checks        # prints both tables, writes core_checks.json
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig

from p2a import CartesianGP, GeoGP, Similarity
from p2a.datasets.demos import demo_names, load_demo
from p2a.metrics import shape_error


@dataclass
class CoreChecksApp:
    """experiments.core_checks's settings: the self-consistency prefixes, the similarity the
    prompts are moved by, the output file."""

    fractions: list[float] = field(default_factory=lambda: [0.3, 0.4, 0.5, 0.6])
    similarity: dict[str, Any] = field(
        default_factory=lambda: {"scale": 1.7, "angle": 0.9, "shift": [0.3, -0.2]})
    output: str = "core_checks.json"


ConfigStore.instance().store(name="core_checks_schema", node=CoreChecksApp)

TRANSFORMS = {"translation": Similarity(1.0, 0.0, np.array([0.15, -0.1])),
              "rotation": Similarity(1.0, np.pi / 3, np.zeros(2)),
              "scaling": Similarity(1.6, 0.0, np.zeros(2))}


def self_consistency(fractions, T: Similarity) -> list[dict]:
    rows = []
    for name in demo_names():
        demo = load_demo(name)
        model = GeoGP(preset="default").fit(demo)
        for f in fractions:
            k = int(f * len(demo))
            pred = model.predict(T.apply(demo[:k]))
            true = T.apply(demo[k - 1:])
            got = np.vstack([true[:1], pred.positions])
            rows.append({"demo": name, "fraction": f, "shape_error": shape_error(true, got),
                         "stop_offset": pred.steps - (len(demo) - k),
                         "stop_reason": pred.stop_reason})
    return rows


def paper_claim() -> list[dict]:
    rows = []
    for name, preset in (("alpha", "paper"), ("s", "paper"), ("treble_clef", "default")):
        demo = load_demo(name)
        k = len(demo) // 2
        H = len(demo) - k
        geo, cart = GeoGP(preset=preset).fit(demo), CartesianGP().fit(demo)
        for kind, T in TRANSFORMS.items():
            prompt, truth = T.apply(demo[:k]), T.apply(demo[k:])
            e = [float(np.linalg.norm(m.predict(prompt, max_steps=H, stop=False).positions
                                      - truth, axis=1).mean()) for m in (geo, cart)]
            rows.append({"demo": name, "preset": preset, "transform": kind,
                         "geogp_mm": e[0] * 1e3, "cartesian_mm": e[1] * 1e3,
                         "ratio": e[1] / e[0]})
    return rows


@hydra.main(config_path="../conf", config_name="core_checks", version_base=None)
def main(cfg: DictConfig) -> dict:
    T = Similarity(cfg.similarity.scale, cfg.similarity.angle, np.array(cfg.similarity.shift))
    sc = self_consistency(list(cfg.fractions), T)
    errs = np.array([r["shape_error"] for r in sc])
    offs = np.array([r["stop_offset"] for r in sc])
    claim = paper_claim()
    summary = {"self_consistency": {"median_shape_error": float(np.median(errs)),
                                    "max_shape_error": float(errs.max()),
                                    "stop_offset_range": [int(offs.min()), int(offs.max())],
                                    "converged": int(sum(r["stop_reason"] == "converged" for r in sc)),
                                    "cases": len(sc), "rows": sc},
               "paper_claim": claim}
    print(f"self-consistency ({len(sc)} prompts): median shape error {np.median(errs):.2%}, "
          f"worst {errs.max():.2%}, stop offset {offs.min()}…{offs.max()} samples")
    print("| demo | preset | transform | GeoGP | Cartesian GP | ratio |\n|---|---|---|---|---|---|")
    for r in claim:
        print(f"| {r['demo']} | {r['preset']} | {r['transform']} | {r['geogp_mm']:.1f} mm | "
              f"{r['cartesian_mm']:.1f} mm | {r['ratio']:.0f}× |")
    out = Path(hydra.core.hydra_config.HydraConfig.get().runtime.output_dir) / cfg.output
    out.write_text(json.dumps(summary, indent=2))
    print(f"saved {out}")
    return summary


if __name__ == "__main__":
    main()
