"""Calibrate the uncertainty tubes of every predictor on other people's demonstrations.

    python -m experiments.calibrate                                # fit on dev, report test
    python -m experiments.calibrate write_bundled=true docs=true   # refresh the shipped ones

For each method: complete every LASA dev-half case (another person's demo, randomly moved,
cut at several fractions, clean and jittered), fit the tube's log-scale model and its
conformal quantiles (:func:`p2a.uncertainty.fit_calibration`), then measure coverage both
ways and sharpness on the test half (random similarity, 0.5 mm jitter, f = 0.3 and 0.5).

A second population: the demonstrator repeating their own skill, as the takeover's operator
does (:mod:`p2a.bench.repeats`: each dev demo — LASA references and the corpus — moved as its
own prompt, smoothly warped by up to a few % of its size, jittered). Another person's prompt
can match the demo as closely as a repeat does and still go elsewhere (on the LASA dev half
some match to a misfit below 7e-4, as closely as the passive takeover's prompt at 5e-4, and
then leave the shape), so no prompt statistic tells the two apart: which population a tube
is for is a choice. Methods with ``repeat: true`` also get ``<name>_repeat``, fitted on dev
repeats and measured on test repeats. Writes calibration JSONs, ``tube.json`` (the numbers)
and the reliability / sharpness figures into the run dir.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

NEUTRAL = {"name": "uncalibrated", "coef": [0.0] * 4, "levels": [0.5], "quantiles": [1.0]}


def collect(method, cases) -> list[dict]:
    """One record per case: the prediction's tube inputs, positions and the truth."""
    from p2a.bench.runner import predict_case

    fitted, records = {}, []
    for case in cases:
        key = (case.shape, case.reference)
        if key not in fitted:
            fitted[key] = method.make().fit(case.reference_demo)
        pred = predict_case(method, fitted[key], case)
        records.append({"inputs": pred.tube_inputs, "positions": pred.positions,
                        "truth": case.truth, "shape": case.shape, "fraction": case.fraction})
    return records


def evaluate(cal, records, levels) -> dict:
    """Coverage both ways at each level, and sharpness: the 95 % tube's median half-width
    over the median distance of predicted samples to the truth."""
    from p2a.uncertainty import _point_to_polyline, scores

    A, B, widths, dists = [], [], [], []
    for r in records:
        sigma = cal.sigma(r["inputs"])
        a, b = scores(r["positions"], sigma, r["truth"])
        A.append(a)
        B.append(b)
        if len(r["positions"]):
            widths.append(cal.quantile(0.95) * sigma)
            dists.append(_point_to_polyline(np.asarray(r["positions"]), np.asarray(r["truth"])))
    A, B = np.concatenate(A), np.concatenate(B)
    grid = np.round(np.arange(0.05, 0.991, 0.01), 2)
    curve = [[float(lv), float(np.mean(A <= cal.quantile(lv))), float(np.mean(B <= cal.quantile(lv)))]
             for lv in grid]
    out = {"levels": {}, "curve": curve}
    for lv in levels:
        q = cal.quantile(lv)
        out["levels"][f"{lv:g}"] = {"predicted_inside": float(np.mean(A <= q)),
                                    "truth_inside": float(np.mean(B <= q))}
    w, d = np.concatenate(widths), np.concatenate(dists)
    out["median_half_width_95"] = float(np.median(w))
    out["median_distance"] = float(np.median(d))
    out["sharpness_ratio"] = float(np.median(w) / np.median(d))
    out["cases"] = len(records)
    return out


def figures(results: dict, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot([0, 1], [0, 1], "k:", lw=1)
    for name, r in results.items():
        c = np.asarray(r["test"]["curve"])
        line, = ax.plot(c[:, 0], c[:, 1], label=f"{name}: predicted inside")
        ax.plot(c[:, 0], c[:, 2], "--", color=line.get_color(), label=f"{name}: truth inside")
    ax.set(xlabel="nominal coverage", ylabel="observed coverage (test half)",
           title="Tube reliability", xlim=(0, 1), ylim=(0, 1))
    ax.legend(fontsize=7)
    rel = out / "uncertainty_reliability.png"
    fig.savefig(rel, dpi=110, bbox_inches="tight")
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    names = list(results)
    w = [results[n]["test"]["median_half_width_95"] * 1e3 for n in names]
    d = [results[n]["test"]["median_distance"] * 1e3 for n in names]
    x = np.arange(len(names))
    ax.bar(x - 0.2, d, 0.4, label="median distance to truth")
    ax.bar(x + 0.2, w, 0.4, label="median 95 % half-width")
    ax.set_xticks(x, names, fontsize=8)
    ax.set(ylabel="mm", title="Tube sharpness (test half)")
    ax.legend(fontsize=8)
    sharp = out / "uncertainty_sharpness.png"
    fig.savefig(sharp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return [rel, sharp]


def repeats(cfg, half: str):
    """Repeat cases (:mod:`p2a.bench.repeats`) of one half: each LASA shape's reference demo
    and each corpus shape."""
    from p2a.bench import lasa
    from p2a.bench.repeats import repeat_cases
    from p2a.corpus import corpus

    node = cfg.repeats
    demos = [(f"lasa/{n}", lasa.load_shape(n)[0]) for n in lasa.split_halves()[half]]
    demos += [(f"corpus/{s.name}", s.points) for s in corpus(half=half)
              if s.kind not in node.skip_kinds]
    return repeat_cases(demos, list(node.fractions), list(node.jitter_steps),
                        seed=int(cfg.seed), half=half, warps=list(node.warps))


def run(cfg: DictConfig, out: Path) -> dict:
    from p2a.bench import lasa
    from p2a.bench.cases import make_cases
    from p2a.bench.method import Method
    from p2a.uncertainty import fit_calibration

    halves = lasa.split_halves()
    dev = make_cases(halves["dev"], fractions=list(cfg.calibrate.fractions),
                     jitter=list(cfg.calibrate.jitter), seed=int(cfg.seed))
    test = make_cases(halves["test"], fractions=list(cfg.evaluate.fractions),
                      jitter=list(cfg.evaluate.jitter), seed=int(cfg.seed))
    methods = OmegaConf.to_container(cfg.methods, resolve=True)
    only = cfg.only
    wanted = {n: s for n, s in methods.items() if only is None or n in only}
    rep = ({h: repeats(cfg, h) for h in ("dev", "test")}
           if any(s.get("repeat") for s in wanted.values()) else {})
    results = {}
    for name, spec in wanted.items():
        node = {**spec["model"], "calibration": NEUTRAL}
        method = Method(name, node, horizon=spec.get("horizon", "model"))
        jobs = [(name, dev, test, {"fitted_on": "LASA dev half, other people's demos",
                                   **OmegaConf.to_container(cfg.calibrate)})]
        if spec.get("repeat"):
            jobs.append((f"{name}_repeat", rep["dev"], rep["test"], {
                "fitted_on": "repeats of the dev demos (LASA references, corpus): moved, "
                             "warped, jittered", **OmegaConf.to_container(cfg.repeats)}))
        for cal_name, fit_cases, test_cases, about in jobs:
            cal = fit_calibration(collect(method, fit_cases), cal_name, {
                **about, "cases": len(fit_cases), "model": spec["model"]})
            results[cal_name] = {"calibration": cal.to_dict(), "test": evaluate(
                cal, collect(method, test_cases), list(cfg.evaluate.levels))}
            (out / f"{cal_name}.json").write_text(json.dumps(cal.to_dict(), indent=1))
            if cfg.write_bundled:
                bundled = Path(str(resources.files("p2a._calibration"))) / f"{cal_name}.json"
                bundled.write_text(json.dumps(cal.to_dict(), indent=1) + "\n")
            t = results[cal_name]["test"]
            print(f"{cal_name}: " + " | ".join(
                f"{lv}: pred {v['predicted_inside']:.3f} truth {v['truth_inside']:.3f}"
                for lv, v in t["levels"].items())
                + f" | 95% half-width / distance {t['sharpness_ratio']:.2f}")
    (out / "tube.json").write_text(json.dumps(
        {n: r["test"] | {"curve": None} for n, r in results.items()}, indent=1))
    if results:
        paths = figures(results, out)
        if cfg.docs:
            docs = Path(__file__).resolve().parents[1] / "docs"
            if not docs.is_dir():
                raise ValueError(f"docs=true writes into the checkout's docs/, and {docs} is "
                                 "not there (an installed p2a has no docs/)")
            for p in paths:
                (docs / p.name).write_bytes(p.read_bytes())
    return results


@hydra.main(config_path="../conf", config_name="calibrate", version_base=None)
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    run(cfg, out)
    print(f"outputs: {out}")


if __name__ == "__main__":
    main()
