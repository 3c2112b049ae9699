"""The paper's simulation study (§IV-A): GeoGP vs the exact (Cartesian) GP on moved prompts.

    python -m experiments.simulate
    python -m experiments.simulate demo.name=heart model@models.geogp=geogp

Writes into the Hydra run dir: ``trajectories.png`` (one panel per transformation: demo,
prompt, truth, predictions), ``errors.png`` (X(t), Y(t) and the paper's running error
E = Σ‖p − p̂‖), ``errors.csv`` (per predicted step), ``errors.json`` (per transformation and
method: E, shape and endpoint errors, steps, stop reason, time) and ``config.yaml``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf


@dataclass
class DemoSource:
    """The demonstration: ``source`` bundled (:func:`p2a.datasets.demos.load_demo` of
    ``name``) or lasa (a :mod:`p2a.datasets.lasa` shape, its demonstration ``lasa_demo``)."""

    source: str = "bundled"
    name: str = "alpha"
    lasa_demo: int = 0


@dataclass
class PromptSpec:
    """The prompt: the first ``fraction`` of the moved demo, cut by ``arclength`` or
    ``samples``, with noise of std ``noise`` (m) drawn from ``seed``."""

    fraction: float = 0.5
    cut: str = "arclength"
    noise: float = 0.0
    seed: int = 0
    min_prompt: int = 12


def _transforms() -> dict:
    """The paper's three moves, p -> c + s R(angle) (p - c) + translation, c the centroid."""
    return {"translation": {"scale": 1.0, "angle_deg": 0.0, "translation": [0.08, -0.05]},
            "scaling": {"scale": 1.6, "angle_deg": 0.0, "translation": [0.0, 0.0]},
            "rotation": {"scale": 1.0, "angle_deg": 75.0, "translation": [0.0, 0.0]}}


@dataclass
class SimulateApp:
    """experiments.simulate's settings: the ``models`` compared (the ``model`` group, selected
    in conf/simulate.yaml), the demo, the prompt, the ``transforms``, the sample period ``dt``
    (s) of the time axes and torch's ``threads``."""

    models: dict[str, Any] = field(default_factory=dict)
    kernel: Any = None
    alignment: Any = None
    demo: DemoSource = field(default_factory=DemoSource)
    prompt: PromptSpec = field(default_factory=PromptSpec)
    transforms: dict[str, Any] = field(default_factory=_transforms)
    dt: float = 0.05
    threads: int = 1


ConfigStore.instance().store(name="simulate_schema", node=SimulateApp)

log = logging.getLogger(__name__)


def load_demo(cfg: DictConfig):
    if cfg.demo.source == "bundled":
        from p2a.datasets.demos import load_demo as bundled

        return bundled(cfg.demo.name)
    if cfg.demo.source == "lasa":
        from p2a.datasets.lasa import load_shape

        return load_shape(cfg.demo.name)[int(cfg.demo.lasa_demo)]
    raise ValueError(f"demo.source must be 'bundled' or 'lasa', got {cfg.demo.source!r}")


def run(cfg: DictConfig, out: Path) -> dict:
    import torch

    from p2a.bench.simulation import (
        error_rows,
        moved_case,
        plot_errors,
        plot_trajectories,
        run_simulation,
        summary,
    )
    from p2a.bench.summary import write_csv, write_json

    torch.set_num_threads(max(1, int(cfg.threads)))
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    demo = load_demo(cfg)
    methods = {key: instantiate(node) for key, node in cfg.models.items()}
    p = cfg.prompt
    cases = {name: moved_case(demo, cfg.demo.name, name, t.scale, t.angle_deg,
                              list(t.translation), p.fraction, p.cut, p.noise, p.seed,
                              p.min_prompt)
             for name, t in cfg.transforms.items()}
    results = run_simulation(demo, methods, cases)
    write_csv(out / "errors.csv", error_rows(results, cfg.dt))
    summ = summary(results)
    write_json(out / "errors.json", {"demo": cfg.demo.name, "results": summ})
    title = f"{cfg.demo.name}: prompt = first {p.fraction:g} of the moved demo"
    plot_trajectories(results, demo, out / "trajectories.png", title)
    plot_errors(results, out / "errors.png", cfg.dt)
    for tname, by_m in summ.items():
        log.info("%-11s %s", tname, "  ".join(
            f"{m}: E={v['E']:.3g} m shape={v['shape_error']:.3g}" for m, v in by_m.items()))
    return summ


@hydra.main(config_path="../conf", config_name="simulate", version_base=None)
def main(cfg: DictConfig) -> None:
    run(cfg, Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    main()
