"""Calibrate the uncertainty tubes of every predictor on the other demonstrations of each shape.

    python -m experiments.calibrate                                # fit on dev, report test
    python -m experiments.calibrate write_bundled=true docs=true   # refresh the shipped ones
    python -m experiments.calibrate -m shard.count=4 shard.index=0,1,2,3   # in shards (or on SLURM:
    python -m experiments.calibrate merge=[multirun/calibrate/<date>]       # docs/cluster.md)

For each method: complete every LASA dev-half case (another demonstration of the shape, randomly moved,
cut at several fractions, clean and jittered), fit the tube's log-scale model and its
conformal quantiles (:func:`p2a.uncertainty.fit_calibration`), then measure coverage both
ways and sharpness on the test half (random similarity, 0.5 mm jitter, f = 0.3 and 0.5).

A second population: the demonstrator repeating their own skill, as the takeover's operator
does (:mod:`p2a.bench.repeats`: each dev demo — LASA references and the corpus — moved as its
own prompt, smoothly warped by up to a few % of its size, jittered). A prompt from another demonstration
can match the demo as closely as a repeat does and still go elsewhere (on the LASA dev half
some match to a misfit below 7e-4, as closely as the passive takeover's prompt at 5e-4, and
then leave the shape), so no prompt statistic tells the two apart: which population a tube
is for is a choice. Methods with ``repeat: true`` also get ``<name>_repeat``, fitted on dev
repeats and measured on test repeats. Writes calibration JSONs, ``tube.json`` (the numbers)
and the reliability / sharpness figures into the run dir.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from p2a.predictors.base import REPLAY_SETTINGS

FRACTIONS = [0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6]


def _methods() -> dict:
    """Calibration name -> how the benchmark builds and calls the model (``default`` also
    gives ``default_repeat``)."""
    return {"default": {"model": {"_target_": "p2a.GeoGP"}, "horizon": "model", "repeat": True},
            "paper": {"model": {"_target_": "p2a.GeoGP", "preset": "paper"}, "horizon": "model"},
            "cartesian_gp": {"model": {"_target_": "p2a.CartesianGP"}, "horizon": "demo"},
            "procrustes_replay": {"model": {"_target_": "p2a.ProcrustesReplay",
                                            **REPLAY_SETTINGS}, "horizon": "model"}}


@dataclass
class Prompts:
    """Prompt lengths (fractions of arc length) and jitter std (m) of a half's cases."""

    fractions: list[float] = field(default_factory=lambda: list(FRACTIONS))
    jitter: list[float] = field(default_factory=lambda: [0.0, 0.0005])


@dataclass
class Repeats:
    """``<name>_repeat``: each demo moved as its own prompt (p2a.bench.repeats).
    ``jitter_steps``: i.i.d. noise, × the demo's mean sample spacing; ``warps``: smooth
    displacement along the curve, largest offset × bbox diagonal; ``skip_kinds``: the corpus's
    1000-sample demos are slow, and no different here."""

    fractions: list[float] = field(default_factory=lambda: list(FRACTIONS))
    jitter_steps: list[float] = field(default_factory=lambda: [0.0, 0.1, 0.25])
    warps: list[float] = field(default_factory=lambda: [0.0, 0.005, 0.01, 0.02])
    skip_kinds: list[str] = field(default_factory=lambda: ["long"])


@dataclass
class Evaluate:
    """The test half, the issue's protocol: prompts and the tube levels reported."""

    fractions: list[float] = field(default_factory=lambda: [0.3, 0.5])
    jitter: list[float] = field(default_factory=lambda: [0.0005])
    levels: list[float] = field(default_factory=lambda: [0.5, 0.8, 0.95])


@dataclass
class Shard:
    """``count`` > 1: complete one shard's cases (round robin over the sorted shapes) and save
    them as records.npz + shard.json; no fit."""

    index: int = 0
    count: int = 1


@dataclass
class CalibrateApp:
    """experiments.calibrate's settings."""

    methods: dict[str, Any] = field(default_factory=_methods)
    only: list[str] | None = None    # method names to run (None: all)
    calibrate: Prompts = field(default_factory=Prompts)   # the dev half, fitted on
    repeats: Repeats = field(default_factory=Repeats)
    evaluate: Evaluate = field(default_factory=Evaluate)
    seed: int = 0
    shard: Shard = field(default_factory=Shard)
    merge: Any = None                # folders holding shards (searched recursively): fit from them
    write_bundled: bool = False      # also write p2a/_calibration/<name>.json (the shipped ones)
    docs: bool = False               # also write docs/uncertainty_*.png


ConfigStore.instance().store(name="calibrate_schema", node=CalibrateApp)

NEUTRAL = {"name": "uncalibrated", "coef": [0.0] * 4, "levels": [0.5], "quantiles": [1.0]}


def collect(method, cases) -> list[dict]:
    """One record per case: the prediction's tube inputs, positions and the truth
    (:func:`p2a.bench.runner.tube_records`)."""
    from p2a.bench.runner import tube_records

    return tube_records(method, cases)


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
    from p2a.bench.repeats import repeat_cases, repeat_demos

    node = cfg.repeats
    demos = repeat_demos(half, list(node.skip_kinds))
    return repeat_cases(demos, list(node.fractions), list(node.jitter_steps),
                        seed=int(cfg.seed), half=half, warps=list(node.warps))


def shard_positions(cases, index: int, count: int) -> list[int]:
    """Positions in ``cases`` of one shard's cases: round robin over the sorted shape names,
    as the benchmark shards (a shape's cases stay in one shard, so it is fitted once there)."""
    from p2a.datasets import lasa

    mine = set(lasa.shard(sorted({c.shape for c in cases}), int(index), int(count)))
    return [i for i, c in enumerate(cases) if c.shape in mine]


def plan(cfg: DictConfig) -> list[dict]:
    """The calibrations ``cfg`` asks for, in order: each its name, :class:`Method`, the cases
    it is fitted on and measured on, and the ``info`` its calibration file records."""
    from p2a.bench.cases import make_cases
    from p2a.bench.method import Method
    from p2a.datasets import lasa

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
    jobs = []
    for name, spec in wanted.items():
        node = {**spec["model"], "calibration": NEUTRAL}
        method = Method(name, node, horizon=spec.get("horizon", "model"))
        pairs = [(name, dev, test, {"fitted_on": "LASA dev half, the other demonstrations of each shape",
                                    **OmegaConf.to_container(cfg.calibrate)})]
        if spec.get("repeat"):
            pairs.append((f"{name}_repeat", rep["dev"], rep["test"], {
                "fitted_on": "repeats of the dev demos (LASA references, corpus): moved, "
                             "warped, jittered", **OmegaConf.to_container(cfg.repeats)}))
        for cal_name, fit_cases, test_cases, about in pairs:
            jobs.append({"name": cal_name, "method": method, "fit": fit_cases, "test": test_cases,
                         "info": {**about, "cases": len(fit_cases), "model": spec["model"]}})
    return jobs


def finish(jobs: list[dict], levels, out: Path, write_bundled: bool = False,
           docs: bool = False) -> dict:
    """Fit and measure each calibration from its records (``job["fit_records"]``,
    ``job["test_records"]``, in case order) and write the run's files."""
    from p2a.uncertainty import fit_calibration

    results = {}
    for job in jobs:
        cal_name = job["name"]
        cal = fit_calibration(job["fit_records"], cal_name, job["info"])
        results[cal_name] = {"calibration": cal.to_dict(),
                             "test": evaluate(cal, job["test_records"], list(levels))}
        (out / f"{cal_name}.json").write_text(json.dumps(cal.to_dict(), indent=1))
        if write_bundled:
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
        if docs:
            docs_dir = Path(__file__).resolve().parents[1] / "docs"
            if not docs_dir.is_dir():
                raise ValueError(f"docs=true writes into the checkout's docs/, and {docs_dir} is "
                                 "not there (an installed p2a has no docs/)")
            for p in paths:
                (docs_dir / p.name).write_bytes(p.read_bytes())
    return results


# ------------------------------------------------------------------------------ shards
SHARD_FILE, RECORDS_FILE = "shard.json", "records.npz"
_SCALARS = ("path_length", "misfit")


def shard_config(cfg: DictConfig) -> dict:
    """What must agree between the shards of one calibration: the config without ``shard``
    and the merge-time switches."""
    c = OmegaConf.to_container(cfg, resolve=True)
    for k in ("shard", "merge", "write_bundled", "docs", "hydra"):
        c.pop(k, None)
    return c


def save_records(path: Path, groups: dict[str, tuple[list[int], list[dict]]]) -> None:
    """Records of several case lists in one ``.npz`` (no pickles): per list its case
    positions, the tube inputs and the ragged positions / truths, concatenated."""
    arrays = {}
    for key, (idx, recs) in groups.items():
        H = [len(r["positions"]) for r in recs]
        T = [len(r["truth"]) for r in recs]
        d = int(np.asarray(recs[0]["truth"]).shape[1]) if recs else 2
        arrays[f"{key}:idx"] = np.asarray(idx, dtype=np.int64)
        for f in _SCALARS:
            arrays[f"{key}:{f}"] = np.asarray([getattr(r["inputs"], f) for r in recs], dtype=np.float64)
        arrays[f"{key}:h_off"] = np.cumsum([0, *H]).astype(np.int64)
        arrays[f"{key}:t_off"] = np.cumsum([0, *T]).astype(np.int64)
        for f in ("positions", "truth"):
            parts = [np.asarray(r[f], dtype=np.float64).reshape(-1, d) for r in recs]
            arrays[f"{key}:{f}"] = np.concatenate(parts) if parts else np.zeros((0, d))
        for f in ("spread", "horizon"):
            parts = [np.asarray(getattr(r["inputs"], f), dtype=np.float64).reshape(-1) for r in recs]
            arrays[f"{key}:{f}"] = np.concatenate(parts) if parts else np.zeros(0)
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, **arrays)
    tmp.replace(path)


def load_records(path: Path, key: str) -> dict[int, dict]:
    """The records of one case list saved by :func:`save_records`, by case position."""
    from p2a.uncertainty import TubeInputs

    with np.load(path, allow_pickle=False) as z:
        a = {f: z[f"{key}:{f}"] for f in ("idx", *_SCALARS, "h_off", "t_off", "positions", "truth",
                                          "spread", "horizon")}
    out = {}
    for j, i in enumerate(a["idx"].tolist()):
        h0, h1 = a["h_off"][j], a["h_off"][j + 1]
        t0, t1 = a["t_off"][j], a["t_off"][j + 1]
        inputs = TubeInputs(a["path_length"][j], a["misfit"][j], a["spread"][h0:h1].copy(),
                            a["horizon"][h0:h1].copy())
        out[i] = {"inputs": inputs, "positions": a["positions"][h0:h1].copy(),
                  "truth": a["truth"][t0:t1].copy()}
    return out


def run_shard(cfg: DictConfig, out: Path) -> dict:
    """Complete one shard's cases of every calibration and save the records (no fit)."""
    if cfg.write_bundled or cfg.docs:
        raise ValueError("write_bundled / docs apply to the merge (merge=[...]), not to a shard")
    index, count = int(cfg.shard.index), int(cfg.shard.count)
    jobs = plan(cfg)
    groups, sizes = {}, []
    for job in jobs:
        for role in ("fit", "test"):
            pos = shard_positions(job[role], index, count)
            groups[f"{job['name']}:{role}"] = (pos, collect(job["method"], [job[role][i] for i in pos]))
        sizes.append({"name": job["name"], "info": job["info"], "fit": len(job["fit"]),
                      "test": len(job["test"])})
    save_records(out / RECORDS_FILE, groups)
    meta = {"index": index, "count": count, "config": shard_config(cfg), "jobs": sizes}
    (out / SHARD_FILE).write_text(json.dumps(meta, indent=1))
    n = sum(len(p) for p, _ in groups.values())
    print(f"shard {index} of {count}: {n} cases; merge with "
          f"python -m experiments.calibrate merge=[<the folders of all {count} shards>]")
    return meta


def find_shards(inputs) -> list[Path]:
    """Every shard folder (one holding ``shard.json``) under the ``inputs``."""
    found = set()
    for root in map(Path, inputs):
        if not root.exists():
            raise FileNotFoundError(f"calibrate merge input not found: {root}")
        hits = [root / SHARD_FILE] if (root / SHARD_FILE).is_file() else []
        found.update(p.parent.resolve() for p in [*hits, *root.rglob(SHARD_FILE)])
    return sorted(found)


def merge(inputs, out: Path, write_bundled: bool = False, docs: bool = False) -> dict:
    """Fit the calibrations from the saved records of all shards: the same files, bit for
    bit, as one unsharded run. Raises, naming them, when shards are missing or disagree."""
    folders = find_shards(inputs)
    if not folders:
        raise FileNotFoundError(f"no {SHARD_FILE} under {[str(p) for p in inputs]}")
    metas = {f: json.loads((f / SHARD_FILE).read_text()) for f in folders}
    first = next(iter(metas.values()))
    for f, m in metas.items():
        if m["count"] != first["count"] or m["config"] != first["config"] or m["jobs"] != first["jobs"]:
            raise ValueError(f"shards disagree: {f} was run with another shard.count or config "
                             f"than {next(iter(metas))}")
    count = first["count"]
    by_index = {m["index"]: f for f, m in metas.items()}   # a shard run twice: the later folder
    missing = sorted(set(range(count)) - set(by_index))
    if missing:
        raise ValueError(
            f"shards {missing} of {count} are missing (found {sorted(by_index)} in "
            f"{len(folders)} folders); rerun only those: python -m experiments.calibrate -m "
            f"shard.count={count} shard.index={','.join(map(str, missing))} <the same overrides>")
    jobs = []
    for spec in first["jobs"]:
        job = {"name": spec["name"], "info": spec["info"]}
        for role in ("fit", "test"):
            recs: dict[int, dict] = {}
            for i in range(count):
                recs.update(load_records(by_index[i] / RECORDS_FILE, f"{spec['name']}:{role}"))
            if sorted(recs) != list(range(spec[role])):
                raise ValueError(f"{spec['name']} {role}: the shards hold {len(recs)} of "
                                 f"{spec[role]} cases")
            job[f"{role}_records"] = [recs[i] for i in range(spec[role])]
        jobs.append(job)
    out.mkdir(parents=True, exist_ok=True)
    return finish(jobs, first["config"]["evaluate"]["levels"], out, write_bundled, docs)


def run(cfg: DictConfig, out: Path) -> dict:
    """One calibration run: unsharded (fit and measure here), one shard (``shard.count`` > 1:
    complete its cases, save the records) or the merge of saved shards (``merge=[...]``)."""
    out.mkdir(parents=True, exist_ok=True)
    if cfg.get("merge"):
        inputs = cfg.merge if OmegaConf.is_list(cfg.merge) else [cfg.merge]
        return merge([str(p) for p in inputs], out, bool(cfg.write_bundled), bool(cfg.docs))
    if int(cfg.shard.count) > 1:
        return run_shard(cfg, out)
    jobs = plan(cfg)
    for job in jobs:
        job["fit_records"] = collect(job["method"], job["fit"])
        job["test_records"] = collect(job["method"], job["test"])
    return finish(jobs, cfg.evaluate.levels, out, bool(cfg.write_bundled), bool(cfg.docs))


@hydra.main(config_path="../conf", config_name="calibrate", version_base=None)
def main(cfg: DictConfig) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    run(cfg, out)
    print(f"outputs: {out}")


if __name__ == "__main__":
    main()
