"""Open-set recognition and calibrated probabilities on LASA: fit the rule on the dev half,
report the test half once.

    python -m experiments.open_set
    python -m experiments.open_set write_bundled=true    # refresh p2a/_open_set/default.json
    python -m experiments.open_set docs=true             # also docs/classification_reliability.png

Writes ``open_set.json`` (the rule), ``rows.csv``, ``summary.json`` and
``classification_reliability.png`` into the run dir and prints, per half and prompt
fraction, how prompts of known and of absent shapes commit, and the ceiling of any rule of
this form (per-band thresholds chosen on the half itself); then the expected calibration
error of the 30-skill library's probabilities (the benchmark's library, every LASA set's
demo 0) on prompts from the other demonstrations of the single-shape sets.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf


@dataclass
class OpenSetApp:
    """experiments.open_set's settings. ``edges``: bands of the best skill's matched fraction;
    ``quantile``: share of the dev half's absent prompts let through per band; ``model``: the
    skills' GeoGP settings; ``docs``: also write docs/classification_reliability.png (a
    checkout only)."""

    fractions: list[float] = field(default_factory=lambda: [0.2, 0.3, 0.5, 0.7, 0.9])
    jitter: list[float] = field(default_factory=lambda: [0.0005])
    edges: list[float] = field(default_factory=lambda: [0.0, 0.25, 0.4, 0.55, 0.7, 0.85, 1.0])
    quantile: float = 0.02
    model: Any = field(default_factory=lambda: {"preset": "default"})
    seed: int = 0
    write_bundled: bool = False
    docs: bool = False


ConfigStore.instance().store(name="open_set_schema", node=OpenSetApp)


def _split(half: str) -> tuple[list[str], list[str]]:
    from p2a.datasets import lasa

    names = [n for n in lasa.split_halves()[half] if not n.startswith(lasa.MIXED_PREFIX)]
    return names[0::2], names[1::2]


def half_rows(cfg: DictConfig, half: str, rule=None) -> list[dict]:
    """One row per prompt of the half: its shape, whether the shape is known, the fraction,
    the best score and matched fraction, and what the library (with ``rule``) decided."""
    from p2a import SkillLibrary
    from p2a.bench.cases import make_cases
    from p2a.datasets import lasa

    known, absent = _split(half)
    lib = SkillLibrary(model=OmegaConf.to_container(cfg.model, resolve=True), open_set=rule)
    for name in known:
        lib.add(name, lasa.load_shape(name)[0])
    rows = []
    for c in make_cases(known + absent, fractions=list(cfg.fractions), jitter=list(cfg.jitter),
                        seed=int(cfg.seed)):
        cl = lib.classify(c.prompt)
        best = cl.best
        rows.append({"half": half, "shape": c.shape, "known": c.shape in known,
                     "fraction": c.fraction, "best": best, "score": cl.scores[best],
                     "matched_fraction": cl.alignments[best].matched_end / len(lib[best].demo),
                     "unknown": cl.unknown, "ambiguous": cl.ambiguous,
                     "committed": cl.committed, "correct": cl.committed and cl.skill == c.shape})
    return rows


def absent_scores(cfg: DictConfig, half: str) -> list[tuple[float, float]]:
    """(best score, matched fraction) of every prompt of every single-shape set of the half,
    classified by a library of the half's *other* sets: each set absent in turn (leave one
    out), so the rule sees as many absent shapes as the half has."""
    from p2a import SkillLibrary
    from p2a.bench.cases import make_cases
    from p2a.datasets import lasa

    known, absent = _split(half)
    names = known + absent
    demos = {n: lasa.load_shape(n)[0] for n in names}
    model = OmegaConf.to_container(cfg.model, resolve=True)
    out = []
    for left_out in names:
        lib = SkillLibrary(model=model)
        for n in names:
            if n != left_out:
                lib.add(n, demos[n])
        for c in make_cases([left_out], fractions=list(cfg.fractions), jitter=list(cfg.jitter),
                            seed=int(cfg.seed)):
            cl = lib.classify(c.prompt)
            out.append((cl.scores[cl.best], cl.alignments[cl.best].matched_end / len(lib[cl.best].demo)))
    return out


def calibration_of_probabilities(cfg: DictConfig) -> dict:
    """Per half: (top-skill probability, right?) of the benchmark's 30-skill library on every
    single-shape prompt of the half, and their expected calibration error."""
    from p2a import SkillLibrary
    from p2a.bench.cases import make_cases, skill_library_demos
    from p2a.bench.reliability import ece
    from p2a.datasets import lasa

    lib = SkillLibrary(model=OmegaConf.to_container(cfg.model, resolve=True))
    for name, demo in skill_library_demos().items():
        lib.add(name, demo)
    out = {}
    for half in ("dev", "test"):
        conf, ok = [], []
        for c in make_cases(half, fractions=list(cfg.fractions), jitter=[0.0, *cfg.jitter],
                            seed=int(cfg.seed)):
            if c.shape.startswith(lasa.MIXED_PREFIX):
                continue
            cl = lib.classify(c.prompt)
            conf.append(max(cl.probabilities.values()))
            ok.append(cl.best == c.shape)
        out[half] = {"confidence": conf, "correct": ok, "ece": ece(conf, ok),
                     "accuracy": float(np.mean(ok)), "prompts": len(ok)}
    return out


def summarise(rows: list[dict]) -> dict:
    """Per fraction: shares of known prompts committed correctly / wrongly, of absent prompts
    committed (always wrong), and of all prompts committed wrongly."""
    out = {}
    for f in sorted({r["fraction"] for r in rows}):
        part = [r for r in rows if r["fraction"] == f]
        known = [r for r in part if r["known"]]
        absent = [r for r in part if not r["known"]]
        wrong = [r for r in part if r["committed"] and not r["correct"]]
        out[repr(f)] = {"known_correct": float(np.mean([r["correct"] for r in known])),
                        "known_wrong": float(np.mean([r["committed"] and not r["correct"]
                                                      for r in known])),
                        "absent_committed": float(np.mean([r["committed"] for r in absent])),
                        "wrong_of_all": len(wrong) / len(part), "prompts": len(part)}
    return out


def ceiling_rows(rows: list[dict], edges: list, share: float) -> dict:
    """Per fraction f ≥ 0.5: the share of known prompts at f that per-band thresholds chosen
    on these rows could commit correctly while at most ``share`` of the absent prompts at
    f ≥ 0.5 commit (:func:`p2a.skills.open_set.threshold_ceiling`)."""
    from p2a.skills.open_set import threshold_ceiling

    absent = [(r["score"], r["matched_fraction"]) for r in rows
              if not r["known"] and r["fraction"] >= 0.5]
    out = {}
    for f in sorted({r["fraction"] for r in rows if r["fraction"] >= 0.5}):
        known = [r for r in rows if r["known"] and r["fraction"] == f]
        right = [(r["score"], r["matched_fraction"]) for r in known
                 if r["best"] == r["shape"] and not r["ambiguous"]]
        out[repr(f)] = threshold_ceiling(absent, right, edges, share)["committed"] / len(known)
    return out


@hydra.main(config_path="../conf", config_name="open_set", version_base=None)
def main(cfg: DictConfig) -> None:
    from p2a.skills.open_set import fit_open_set

    out = Path(HydraConfig.get().runtime.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    absent = absent_scores(cfg, "dev")
    rule = fit_open_set(absent, list(cfg.edges), float(cfg.quantile), "default",
                        {"fitted_on": "LASA dev half, each single-shape set left out of a "
                                      "library of the others in turn",
                         "fractions": list(cfg.fractions), "jitter": list(cfg.jitter)})
    (out / "open_set.json").write_text(json.dumps(rule.to_dict(), indent=1))
    rows = half_rows(cfg, "dev", rule) + half_rows(cfg, "test", rule)
    with open(out / "rows.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    summary = {h: summarise([r for r in rows if r["half"] == h]) for h in ("dev", "test")}
    ceilings = {h: ceiling_rows([r for r in rows if r["half"] == h], list(cfg.edges),
                                float(cfg.quantile)) for h in ("dev", "test")}
    for h, c in ceilings.items():
        for f, v in c.items():
            summary[h][f]["known_correct_ceiling"] = v
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print("thresholds per matched-fraction band:",
          ", ".join(f"[{a:g}, {b:g}): {t:.4f}" for a, b, t in
                    zip(rule.edges[:-1], rule.edges[1:], rule.thresholds)))
    print("| half | f | known: correct commits | known: wrong commits | absent: commits | "
          "wrong or absent commits, of all | ceiling of correct commits |")
    print("|---|---|---|---|---|---|---|")
    for h, s in summary.items():
        for f, v in s.items():
            ceiling = v.get("known_correct_ceiling")
            print(f"| {h} | {float(f):g} | {v['known_correct']:.3f} | {v['known_wrong']:.3f} | "
                  f"{v['absent_committed']:.3f} | {v['wrong_of_all']:.3f} | "
                  f"{'—' if ceiling is None else f'{ceiling:.3f}'} |")
    print(f"ceiling: the most correct commits of any per-band thresholds chosen on the half itself "
          f"that let at most {cfg.quantile:g} of its absent prompts at f >= 0.5 commit")
    cal = calibration_of_probabilities(cfg)
    from p2a.bench.reliability import plot_reliability

    curves = {f"{h} half": (v["confidence"], v["correct"]) for h, v in cal.items()}
    plot_reliability(curves, out / "classification_reliability.png")
    if cfg.docs:
        plot_reliability(curves, Path(__file__).resolve().parents[1] / "docs" /
                         "classification_reliability.png")
    summary["probabilities"] = {h: {k: v[k] for k in ("ece", "accuracy", "prompts")}
                                for h, v in cal.items()}
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    for h, v in cal.items():
        print(f"probabilities, 30-skill library, {h} half: expected calibration error "
              f"{v['ece']:.3f} (top-1 {v['accuracy']:.3f}, {v['prompts']} prompts)")
    if cfg.write_bundled:
        from importlib import resources

        from p2a.atomic import atomic_open

        with atomic_open(Path(str(resources.files("p2a._open_set"))) / "default.json") as fh:
            fh.write(json.dumps(rule.to_dict(), indent=1).encode())
    print(f"outputs: {out}")


if __name__ == "__main__":
    main()
