"""Benchmark one method on the LASA handwriting set (cross-demo protocol).

    python -m experiments.benchmark                                  # GeoGP default, 30 shapes
    python -m experiments.benchmark model=dmp benchmark.shapes=dev
    python -m experiments.benchmark data.surface=mixed               # 3-D: LASA on surfaces
    python -m experiments.benchmark -m model=geogp_paper,geogp,cartesian_gp,procrustes_replay,dmp
    python -m experiments.summarise inputs=[multirun/benchmark/<date>]

Writes into the Hydra run dir: ``cases.csv`` (one row per case), ``classification.csv``
(GeoGP methods), ``gallery.json``, ``summary.md``, ``results.json``, ``method.json``,
``config.yaml`` and the figures. See docs/benchmark.md.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

log = logging.getLogger(__name__)


@dataclass
class Shard:
    """Round robin over the selected shapes (sorted): this job takes shard ``index`` of ``count``."""

    index: int = 0
    count: int = 1


@dataclass
class Cases:
    """Which cases the benchmark makes (p2a.bench.cases.make_cases)."""

    shapes: Any = "all"              # all | dev | test | a shape name | a list of names / halves
    shard: Shard = field(default_factory=Shard)
    references: list[int] = field(default_factory=lambda: [0])   # demo fitted on, per shape
    fractions: list[float] = field(default_factory=lambda: [0.2, 0.3, 0.5])  # of arc length
    jitter: list[float] = field(default_factory=lambda: [0.0, 0.0005])  # prompt noise std (m)
    seed: int = 0
    scale_range: list[float] = field(default_factory=lambda: [0.5, 2.0])
    translation_range: float = 0.2   # metres, each axis
    rotate: bool = True
    min_prompt: int = 12             # fewest prompt samples (models need at least their window)
    max_targets: int | None = None   # target demos per (shape, reference); None = all
    max_cases: int | None = None     # evenly spaced subset of the generated cases; None = all


@dataclass
class Data:
    """LASA preparation (p2a.datasets.lasa.prepare)."""

    n_samples: int = 200             # resampled uniformly in time
    unit_scale: float = 0.004        # metres per LASA unit: the largest shape spans ~20 cm
    resample: str = "time"           # time | arclength
    # None: planar LASA; 3-D: every demo of a shape drawn onto one surface —
    # cylinder | sphere | saddle | bent_board | mixed (in turn)
    surface: str | None = None


@dataclass
class Classify:
    """The skill-library study, for methods with ``classify: true`` (the GeoGP rows)."""

    enabled: bool = True
    fractions: list[float] = field(default_factory=lambda: [0.2, 0.3, 0.5])
    jitter: list[float] = field(default_factory=lambda: [0.0, 0.0005])


@dataclass
class Gallery:
    """Example completions kept for the gallery figure."""

    cases: int = 8
    fraction: float = 0.3
    jitter: float = 0.0


@dataclass
class BenchmarkApp:
    """experiments.benchmark's settings (conf/benchmark.yaml selects the groups)."""

    model: Any = None                # conf/model/*
    kernel: Any = None               # conf/kernel/*: overrides GeoGP's GP settings when chosen
    alignment: Any = None            # conf/alignment/*: overrides GeoGP's alignment when chosen
    benchmark: Cases = field(default_factory=Cases)
    data: Data = field(default_factory=Data)
    classify: Classify = field(default_factory=Classify)
    gallery: Gallery = field(default_factory=Gallery)
    progress: bool = True            # tqdm bar over cases
    threads: int = 1                 # torch / BLAS threads per job (jobs run side by side)


ConfigStore.instance().store(name="benchmark_schema", node=BenchmarkApp)


def _limit_threads(n: int):
    import torch

    torch.set_num_threads(max(1, int(n)))
    try:
        from threadpoolctl import threadpool_limits

        return threadpool_limits(max(1, int(n)))
    except ImportError:  # pragma: no cover - threadpoolctl comes with joblib
        return None


def select_cases(cfg: DictConfig):
    """The shard's cases, after ``max_cases``."""
    from p2a.bench.cases import make_cases
    from p2a.datasets import lasa

    b, d = cfg.benchmark, cfg.data
    shapes = lasa.shard(lasa.resolve_shapes(OmegaConf.to_object(b.shapes)
                                            if OmegaConf.is_config(b.shapes) else b.shapes),
                        int(b.shard.index), int(b.shard.count))
    if not shapes:
        return [], shapes
    cases = make_cases(shapes, fractions=list(b.fractions), jitter=list(b.jitter), seed=b.seed,
                       references=list(b.references), scale_range=list(b.scale_range),
                       translation_range=b.translation_range, rotate=b.rotate,
                       min_prompt=b.min_prompt, n_samples=d.n_samples, unit_scale=d.unit_scale,
                       resample=d.resample, max_targets=b.max_targets,
                       surface=d.get("surface"))
    if b.max_cases is not None and len(cases) > int(b.max_cases):
        idx = np.unique(np.linspace(0, len(cases) - 1, int(b.max_cases)).round().astype(int))
        cases = [cases[i] for i in idx]
    return cases, shapes


def gallery_ids(cases, cfg: DictConfig) -> list[str]:
    """One clean case per shape at the gallery fraction, spread over the shapes."""
    g = cfg.gallery
    pick: dict[str, str] = {}
    for c in cases:
        if abs(c.fraction - g.fraction) < 1e-9 and abs(c.jitter - g.jitter) < 1e-12:
            pick.setdefault(c.shape, c.case_id)
    ids = [pick[s] for s in sorted(pick)]
    if len(ids) > g.cases:
        step = len(ids) / g.cases
        ids = [ids[int(i * step)] for i in range(g.cases)]
    return ids


def variant_of(choices: dict) -> str:
    """``"alignment=paper,kernel=rbf_trained"`` for the kernel / alignment groups chosen."""
    return ",".join(f"{g}={choices[g]}" for g in ("alignment", "kernel") if choices.get(g))


def run(cfg: DictConfig, out: Path, variant: str = "") -> dict:
    """The benchmark job body (separate from Hydra so tests and notebooks can call it).

    ``variant`` (e.g. ``"kernel=rbf_trained"``) is appended to the method's name and label,
    so variants of one model stay apart when jobs are merged.
    """
    from p2a.bench.cases import skill_library_demos
    from p2a.bench.runner import build_library, run_classification, run_completion
    from p2a.bench.summary import write_csv, write_json, write_report

    out.mkdir(parents=True, exist_ok=True)
    limits = _limit_threads(cfg.threads)
    method = instantiate(cfg.model)
    if variant:
        method.name = f"{method.name}[{variant}]"
        method.label = f"{method.label} [{variant}]"
    (out / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    write_json(out / "method.json", method.describe())

    cases, shapes = select_cases(cfg)
    log.info("%s: %d cases on %d shapes (%s)", method.name, len(cases), len(shapes),
             ", ".join(shapes))
    keep = set(gallery_ids(cases, cfg))
    rows, kept = run_completion(method, cases, progress=cfg.progress, keep=keep)
    write_csv(out / "cases.csv", rows)

    class_rows: list[dict] = []
    if cfg.classify.enabled and method.classify and cases:
        fr = [float(f) for f in cfg.classify.fractions]
        jit = [float(j) for j in cfg.classify.jitter]
        ccases = [c for c in cases if any(abs(c.fraction - f) < 1e-9 for f in fr)
                  and any(abs(c.jitter - j) < 1e-12 for j in jit)]
        refs = sorted({c.reference for c in ccases})
        for ref in refs:
            demos = skill_library_demos(ref, cfg.data.n_samples, cfg.data.unit_scale,
                                        cfg.data.resample, cfg.data.get("surface"))
            library = build_library(method, demos)
            class_rows += run_classification(
                method, library, [c for c in ccases if c.reference == ref],
                progress=cfg.progress)
        write_csv(out / "classification.csv", class_rows)

    by_id = {c.case_id: c for c in cases}
    gallery = {"cases": {cid: {"prompt": by_id[cid].prompt.tolist(),
                               "truth": by_id[cid].truth.tolist()} for cid in kept},
               "predictions": {method.name: {cid: xy.tolist() for cid, xy in kept.items()}},
               "labels": {method.name: method.display}}
    (out / "gallery.json").write_text(json.dumps(gallery))
    agg = write_report(out, rows, class_rows, gallery,
                       title=f"Benchmark: {method.display}, {len(shapes)} shapes")
    if limits is not None:
        limits.unregister()
    fails = sum(1 for r in rows if r.get("error"))
    log.info("%d cases, %d failed; summary in %s", len(rows), fails, out / "summary.md")
    med = [r["shape_error"] for r in rows if np.isfinite(r["shape_error"])]
    return {"median_shape_error": float(np.median(med)) if med else float("nan"),
            "cases": len(rows), "failures": fails, "aggregate": agg}


@hydra.main(config_path="../conf", config_name="benchmark", version_base=None)
def main(cfg: DictConfig) -> float:
    hc = HydraConfig.get()
    variant = variant_of(dict(hc.runtime.choices))
    return run(cfg, Path(hc.runtime.output_dir), variant)["median_shape_error"]


if __name__ == "__main__":
    main()
