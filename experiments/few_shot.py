"""The few-shot study (p2a.bench.few_shot): a skill learned from K renditions, other demos as prompts.

    python -m experiments.few_shot                  # GeoGP(), K = 1, 2, 3, 5, the test half
    python -m experiments.few_shot half=dev         # the half settings are chosen on
    python -m experiments.few_shot "ks=[1,3]" max_prompts=2     # a quick look
    python -m experiments.few_shot fit_calibration=true        # refit the tubes on the dev half
    python -m experiments.few_shot half=dev scale.only=true    # the scale section alone
    python -m experiments.few_shot repeats.only=true           # the repeats section alone

With ``fit_calibration=true`` the app fits, for each K ≥ 2 of ``ks``, the tube calibrations of
skills of K renditions on the dev half's cases instead of reporting: ``few_shot_<K>`` on other
demonstrations' prompts and ``few_shot_repeat_<K>`` on the demonstrator's own repeats (into the
run dir, and into ``p2a/_calibration`` with ``write_bundled=true``).

**Repeats** (``repeats``, on by default; ``repeats.only=true`` runs it alone;
:func:`repeats_table`): the tube when the renditions
and the prompt are the demonstrator's own repeats, as in the takeover after learning from use
(p2a.bench.repeats.rendition_repeat_cases: K + 1 moved, smoothly warped repeats of each LASA
reference and corpus shape of the half, the last one the prompt), scored with
``repeats.model``, the takeover's model. Writes repeat_rows.csv.

For each K the prompts are the shape's demos that are not renditions (demo K on); the K = 1
model is also scored on each K's prompts, so every ratio compares the same prompts; the
peers (``peers``) get the same renditions. With ``recognition`` (on by default) it also runs
open-set recognition per K (p2a.bench.few_shot.recognition_rows). Writes rows.csv,
summary.json and few_shot.png (median, p90 and tube coverage against K) into the run dir and
prints one table row per method and K, then the recognition table.

**Commits among 1000 skills** (``scale``, on by default; ``scale.only=true`` runs it alone;
:func:`scale_table`, p2a.bench.few_shot.scale_rows). As in experiments.perf (g) — "26 shapes
among 974 distractors, default library" — one ``SkillLibrary`` (the app's ``model``, the
default open-set rule ``open_set="default"``) holds all 26 single-shape LASA sets, of both
halves, each learned from K renditions (demos 0 … K−1, K in ``ks``, K = 1 added), and
distractor skills (p2a.bench.distractors, seed ``seed``, one rendition each) up to
``scale.skills`` (1000). The distractors are fitted once and shared across K; only the 26
shapes' skills are refitted per K. Prompts: each of the half's shapes' demos K … 6, moved by a
random similarity (scale 0.5–2, rotation, shift ±0.2 m), ``jitter`` (0.5 mm), cut at
``scale.fractions`` (0.3 / 0.5 / 0.7 / 0.9) of their arc length (p2a.bench.cases.make_cases,
the recognition section's prompts of the half). Per (rule, K, f): correct commits (committed
to the prompt's own skill), wrong commits (to any other skill, a distractor or another shape)
and no commit (unknown or ambiguous), as shares of the prompts with their counts. The rule
``none`` is the same classification without the open-set rule (its best skill, committed
unless ambiguous: what ``open_set=None`` returns, the rule only gates); the last column is
the signature index's recall (the prompt's own skill among the candidates it aligned). Writes
scale_rows.csv, scale.csv and scale.md; the summary gets the rows with ``"scale": true``.
With ``max_shapes`` the library holds only the prompted shapes (quick runs).
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from p2a.config import checked


def _peers() -> dict:
    return {"MultiReferenceReplay": {
                "_target_": "p2a.predictors.multi_reference_replay.MultiReferenceReplay"},
            "ProMP": {"_target_": "p2a.predictors.promp.ProMPPeer"}}


@dataclass
class ScaleSection:
    """Commits among many skills (:func:`scale_table`): ``enabled``; ``skills``: the library's
    size, the 26 single-shape LASA sets and distractors; ``fractions``: prompt lengths;
    ``only``: run this section alone (no few-shot rows, peers or recognition)."""

    enabled: bool = True
    skills: int = 1000
    fractions: list[float] = field(default_factory=lambda: [0.3, 0.5, 0.7, 0.9])
    only: bool = False

    def __post_init__(self):
        if int(self.skills) < 1:
            raise ValueError(f"scale.skills must be positive, got {self.skills}")


def _repeat_model() -> dict:
    """The takeover's model (p2a.sim.takeover.setup.TAKEOVER_MODEL): tubes for repeats."""
    import copy

    from p2a.sim.takeover.setup import TAKEOVER_MODEL

    return {"_target_": "p2a.GeoGP", **copy.deepcopy(TAKEOVER_MODEL)}


@dataclass
class RepeatsSection:
    """The demonstrator's own repeats as renditions (:func:`repeats_table`,
    p2a.bench.repeats.rendition_repeat_cases): ``enabled``; ``model``: the one scored (the
    takeover's, whose tubes are for repeats); ``fractions`` / ``jitter_steps``: the prompts
    (jitter × the mean sample spacing); ``warps``: each repeat's largest smooth displacement,
    × the demo's bounding-box diagonal, drawn from these; ``fit_fractions`` /
    ``fit_jitter_steps``: the dev cases ``fit_calibration`` fits ``few_shot_repeat_<K>`` on;
    ``only``: run this section alone."""

    enabled: bool = True
    model: Any = field(default_factory=_repeat_model)
    fractions: list[float] = field(default_factory=lambda: [0.3, 0.5])
    jitter_steps: list[float] = field(default_factory=lambda: [0.1])
    warps: list[float] = field(default_factory=lambda: [0.005, 0.01, 0.02])
    fit_fractions: list[float] = field(default_factory=lambda: [0.2, 0.3, 0.4, 0.5])
    fit_jitter_steps: list[float] = field(default_factory=lambda: [0.0, 0.1, 0.25])
    only: bool = False


@dataclass
class FewShotApp:
    """experiments.few_shot's settings. ``model``: GeoGP() (the project's best settings);
    ``peers``: compared on the same renditions and prompts (None: none); ``ks``: renditions
    per skill, demos 0 .. K-1 of each single-shape LASA set; ``half``: dev | test | None
    (both), settings are chosen on dev; ``fractions``: prompt length, as a fraction of the
    prompt demo's arc length; ``jitter``: std (m) of noise added to the prompt samples;
    ``recognition``: also open-set recognition per K (the bundled rule and each skill's own);
    ``scale``: commits among ``scale.skills`` skills per K (:class:`ScaleSection`);
    ``repeats``: the tube on the demonstrator's own repeats per K (:class:`RepeatsSection`);
    ``library``: further ``SkillLibrary`` settings of the recognition and scale sections'
    libraries (e.g. ``+library.second_rendition=true``); ``max_shapes`` / ``max_prompts``: the
    first that many shapes of the half, cases per (shape, K) (quick runs); ``fit_calibration``:
    fit the tube calibrations of K >= 2 on the dev half instead, ``write_bundled``: also into
    p2a/_calibration (a checkout only)."""

    model: Any = field(default_factory=lambda: {"_target_": "p2a.GeoGP"})
    peers: dict[str, Any] | None = field(default_factory=_peers)
    ks: list[int] = field(default_factory=lambda: [1, 2, 3, 5])
    half: str | None = "test"
    fractions: list[float] = field(default_factory=lambda: [0.3, 0.5])
    jitter: list[float] = field(default_factory=lambda: [0.0005])
    seed: int = 0
    recognition: bool = True
    recognition_fractions: list[float] = field(default_factory=lambda: [0.3, 0.5, 0.7, 0.9])
    max_shapes: int | None = None
    max_prompts: int | None = None
    fit_calibration: bool = False
    write_bundled: bool = False
    scale: ScaleSection = field(default_factory=ScaleSection)
    repeats: RepeatsSection = field(default_factory=RepeatsSection)
    library: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if self.half not in ("dev", "test", None):
            raise ValueError(f"half must be dev, test or null, got {self.half!r}")
        if not self.ks or min(self.ks) < 1:
            raise ValueError(f"ks must be positive rendition counts, got {list(self.ks)}")
        if "model" in self.library:
            raise ValueError("library.model: the libraries' model is the app's model setting")
        from p2a import SkillLibrary

        SkillLibrary.from_config({"open_set": "default", **self.library})   # a bad one named now


ConfigStore.instance().store(name="few_shot_schema", node=FewShotApp)


def _shapes(cfg) -> list[str]:
    from p2a.datasets import lasa

    halves = lasa.split_halves()
    names = halves["dev"] + halves["test"] if cfg.half is None else halves[cfg.half]
    names = [n for n in names if not n.startswith(lasa.MIXED_PREFIX)]
    return names[: cfg.max_shapes] if cfg.max_shapes else names


def _ks(cfg) -> list[int]:
    """The app's ``ks``, with K = 1 first where it is missing (every ratio is to K = 1)."""
    ks = [int(k) for k in cfg.ks]
    return ks if 1 in ks else [1] + ks


def summary_table(rows: list[dict], ks) -> list[dict]:
    """Per (method, K): median and p90 shape error, their ratios to the same method's K = 1
    model on the same prompts, tube coverage at 50 / 80 / 95 %, the 95 % width ratio and the
    fit time."""
    from p2a.bench.few_shot import summarise_few_shot

    out = []
    for method in dict.fromkeys(r["method"] for r in rows):
        mine = [r for r in rows if r["method"] == method]
        for k in ks:
            part = [r for r in mine if r["k"] == k]
            if not part:
                continue
            ids = {r["case"] for r in part}
            base = [r for r in mine if r["k"] == 1 and r["case"] in ids]
            s = {"method": method, **summarise_few_shot([{**r, "half": "all"} for r in part])[0], "k": k}
            if base and k != 1:
                b = summarise_few_shot([{**r, "half": "all"} for r in base])[0]
                s.update(median_ratio=s["median"] / b["median"], p90_ratio=s["p90"] / b["p90"])
            out.append(s)
    return out


def run(cfg: DictConfig, out: Path) -> list[dict]:
    from hydra.utils import instantiate

    from p2a.bench.few_shot import few_shot_rows

    ks = _ks(cfg)
    methods = {"GeoGP": OmegaConf.to_container(cfg.model, resolve=True)}
    methods.update({name: OmegaConf.to_container(node, resolve=True)
                    for name, node in (cfg.peers or {}).items()})
    shapes, rows = _shapes(cfg), []
    for label, node in methods.items():
        got = few_shot_rows(lambda node=node: instantiate(node, _convert_="all"), shapes, ks=ks,
                            fractions=list(cfg.fractions), jitter=list(cfg.jitter),
                            first_prompt=None, seed=int(cfg.seed), max_prompts=cfg.max_prompts)
        rows += [{**r, "method": label} for r in got]
    with open(out / "rows.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=sorted({key for r in rows for key in r}))
        w.writeheader()
        w.writerows(rows)
    table = summary_table(rows, ks)
    if cfg.recognition:
        table += recognition_table(cfg, methods["GeoGP"], shapes, ks)
    if cfg.scale.enabled:
        table += scale_table(cfg, methods["GeoGP"], ks, out)
    if cfg.repeats.enabled:
        table += repeats_table(cfg, ks, out)
    (out / "summary.json").write_text(json.dumps(table, indent=1))
    _plot(table, out / "few_shot.png")
    print("| method | K | cases | median | p90 | median ÷ K=1 | p90 ÷ K=1 | cover 50 / 80 / 95 % | "
          "95 % width ÷ distance | fit s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for s in (s for s in table if "method" in s):
        print(f"| {s['method']} | {s['k']} | {s['cases']} | {s['median']:.4f} | {s['p90']:.4f} | "
              f"{s.get('median_ratio', 1.0):.2f} | {s.get('p90_ratio', 1.0):.2f} | {_tube_cells(s)} | "
              f"{s['fit_s']:.3f} |")
    return table


def _library(cfg, node: dict):
    """An empty library of the app's ``model`` with the default open-set rule and the app's
    further ``library`` settings (``ValueError`` naming an unknown one)."""
    from p2a import SkillLibrary

    return SkillLibrary.from_config({"open_set": "default",
                                     **OmegaConf.to_container(cfg.library, resolve=True),
                                     "model": node})


def recognition_table(cfg, node: dict, shapes: list[str], ks) -> list[dict]:
    """Open-set recognition per K (p2a.bench.few_shot.recognition_rows, the bundled rule and
    each skill's own): printed, and returned as rows of the summary."""
    from p2a.bench.few_shot import recognition_rows, summarise_recognition

    out = []
    for k in ks:
        rows = recognition_rows(lambda: _library(cfg, node), shapes, k,
                                list(cfg.recognition_fractions), list(cfg.jitter), int(cfg.seed))
        out += [{"recognition": True, **s} for s in summarise_recognition(rows)]
    print("| K | f | known prompts | correct | wrong | absent prompts | absent committed |")
    print("|---|---|---|---|---|---|---|")
    for s in out:
        print(f"| {s['k']} | {s['fraction']:g} | {s['known']} | {s['correct']:.3f} | {s['wrong']:.3f} | "
              f"{s['absent']} | {s['absent_committed']:.3f} |")
    return out


def repeats_table(cfg, ks, out: Path) -> list[dict]:
    """The tube on the demonstrator's own repeats (p2a.bench.few_shot.repeat_rows) per K of
    ``ks`` (at K = 1 one warped repeat is the skill), for ``repeats.model``; prompts of the
    half's repeat demos (LASA references and the corpus, both halves when ``half`` is null).
    Writes repeat_rows.csv, prints the table and returns its rows."""
    from hydra.utils import instantiate

    from p2a.bench.few_shot import repeat_rows, summarise_few_shot
    from p2a.bench.repeats import repeat_demos
    from p2a.bench.summary import write_csv

    node, rep = OmegaConf.to_container(cfg.repeats.model, resolve=True), cfg.repeats
    halves = ["dev", "test"] if cfg.half is None else [cfg.half]
    rows = []
    for half in halves:
        demos = repeat_demos(half)[: cfg.max_shapes] if cfg.max_shapes else repeat_demos(half)
        rows += repeat_rows(lambda: instantiate(node, _convert_="all"), demos,
                            list(ks), list(rep.fractions), list(rep.jitter_steps),
                            list(rep.warps), int(cfg.seed), half)
    write_csv(out / "repeat_rows.csv", rows)
    table = [{"repeats": True, **s} for s in summarise_few_shot(rows)]
    print("| repeats | K | cases | median | cover 50 / 80 / 95 % | 95 % width ÷ distance |")
    print("|---|---|---|---|---|---|")
    for s in table:
        print(f"| {s['half']} | {s['k']} | {s['cases']} | {s['median']:.4f} | {_tube_cells(s)} |")
    return table


def _tube_cells(s: dict) -> str:
    """A summary row's tube as two table cells: coverage at 50 / 80 / 95 % and the width ratio
    (nan where the method has no tube).

    >>> _tube_cells({"covered_0.5": 0.5, "covered_0.8": 0.81, "covered_0.95": 0.949, "width_ratio": 3.0})
    '0.500 / 0.810 / 0.949 | 3.00'
    """
    nan = float("nan")
    return (f"{s.get('covered_0.5', nan):.3f} / {s.get('covered_0.8', nan):.3f} / "
            f"{s.get('covered_0.95', nan):.3f} | {s.get('width_ratio', nan):.2f}")


def scale_table(cfg, node: dict, ks, out: Path) -> list[dict]:
    """Commits among ``scale.skills`` skills per K (p2a.bench.few_shot.scale_rows): the library
    (the default open-set rule) holds all 26 single-shape LASA sets (with ``max_shapes``: the
    prompted ones only), each of K renditions, and distractors up to ``scale.skills``; the
    prompts are the half's. Writes scale_rows.csv (one row per prompt and rule), scale.csv and
    scale.md (per rule, K and fraction) into ``out``, prints the table and returns its rows."""
    from p2a.bench.few_shot import scale_rows, summarise_scale
    from p2a.bench.summary import write_csv
    from p2a.datasets import lasa

    shapes = _shapes(cfg)
    library = shapes if cfg.max_shapes else [n for n in lasa.shape_names()
                                             if not n.startswith(lasa.MIXED_PREFIX)]
    t0 = time.perf_counter()
    rows = scale_rows(lambda: _library(cfg, node), shapes, ks,
                      int(cfg.scale.skills), list(cfg.scale.fractions), list(cfg.jitter),
                      int(cfg.seed), library_shapes=library, max_prompts=cfg.max_prompts)
    seconds = time.perf_counter() - t0
    table = summarise_scale(rows)
    write_csv(out / "scale_rows.csv", rows)
    write_csv(out / "scale.csv", table)
    text = scale_markdown(table, len(library), seconds)
    (out / "scale.md").write_text(text + "\n")
    print(text)
    return [{"scale": True, **s} for s in table]


def scale_markdown(table: list[dict], shapes: int, seconds: float) -> str:
    """The scale section's markdown: one row per (rule, K, fraction), each outcome as the
    share of the prompts (their count).

    The last column is the index's recall: the share of prompts whose own skill was among
    the skills aligned (all of them in a library the index does not narrow).

    >>> row = {"open_set": "default", "k": 3, "fraction": 0.5, "prompts": 4, "skills": 1000,
    ...        "correct": 2, "wrong": 0, "no_commit": 2, "unknown": 2, "ambiguous": 0, "indexed": 4}
    >>> print(scale_markdown([row], 26, 1.0).splitlines()[-1])
    | default | 3 | 0.5 | 4 | 0.500 (2) | 0.000 (0) | 0.500 (2) | 2 / 0 | 1.000 (4) |
    """
    skills = max((s["skills"] for s in table), default=0)
    lines = [f"Commits among {skills} skills ({shapes} shapes of K renditions, the rest "
             f"distractors), {seconds:.0f} s:", "",
             "| open_set | K | f | prompts | correct | wrong | no commit | unknown / ambiguous "
             "| index recall |", "|---|---|---|---|---|---|---|---|---|"]
    for s in table:
        cells = [f"{s[key] / s['prompts']:.3f} ({s[key]})"
                 for key in ("correct", "wrong", "no_commit", "indexed")]
        lines.append(f"| {s['open_set']} | {s['k']} | {s['fraction']:g} | {s['prompts']} | "
                     f"{' | '.join(cells[:3])} | {s['unknown']} / {s['ambiguous']} | {cells[3]} |")
    return "\n".join(lines)


def _plot(table: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = [s for s in table if "method" in s]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    for method in dict.fromkeys(s["method"] for s in table):
        mine = [s for s in table if s["method"] == method]
        k = [s["k"] for s in mine]
        line, = axes[0].plot(k, [s["median"] for s in mine], "o-", label=f"{method} median")
        axes[0].plot(k, [s["p90"] for s in mine], "s--", color=line.get_color(), label=f"{method} p90")
        if method == "GeoGP":
            for level in (0.5, 0.8, 0.95):
                axes[1].plot(k, [s.get(f"covered_{level:g}", float("nan")) for s in mine], "o-",
                             label=f"{level:.0%} tube")
                axes[1].axhline(level, color="0.7", lw=0.8)
    axes[0].set(xlabel="renditions K", ylabel="shape error", title="Accuracy")
    axes[1].set(xlabel="renditions K", ylabel="truth inside", title="GeoGP tube coverage", ylim=(0, 1.02))
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fit_calibrations(cfg: DictConfig, out: Path) -> list[str]:
    """The few-shot tube calibrations, per K ≥ 2 of ``ks``, fitted on the dev half:
    ``few_shot_<K>`` on other demonstrations' prompts and, with ``repeats.enabled``,
    ``few_shot_repeat_<K>`` on the demonstrator's own repeats."""
    from hydra.utils import instantiate

    from p2a.bench.few_shot import fit_few_shot_calibration, fit_repeat_calibration
    from p2a.bench.repeats import repeat_demos
    from p2a.datasets import lasa

    node = OmegaConf.to_container(cfg.model, resolve=True)

    def make():   # the tube inputs do not depend on the model's calibrations: one model serves both
        return instantiate(node, _convert_="all")

    dev = [n for n in lasa.split_halves()["dev"] if not n.startswith(lasa.MIXED_PREFIX)]
    rep = cfg.repeats
    written = []
    for k in sorted({int(k) for k in cfg.ks if int(k) >= 2}):
        cals = [fit_few_shot_calibration(make, dev, ks=(k,), name=f"few_shot_{k}")]
        if rep.enabled:
            cals.append(fit_repeat_calibration(make, repeat_demos("dev"), k, list(rep.fit_fractions),
                                               list(rep.fit_jitter_steps), list(rep.warps),
                                               int(cfg.seed), name=f"few_shot_repeat_{k}"))
        for cal in cals:
            text = json.dumps(cal.to_dict(), indent=1)
            (out / f"{cal.name}.json").write_text(text)
            if cfg.write_bundled:
                bundled = Path(__file__).resolve().parents[1] / "p2a" / "_calibration"
                (bundled / f"{cal.name}.json").write_text(text)
            written.append(cal.name)
            print(f"{cal.name}: coef {[round(float(c), 4) for c in cal.coef]}, {cal.info['cases']} cases")
    return written


@hydra.main(config_path="../conf", config_name="few_shot", version_base=None)
def main(cfg: DictConfig) -> None:
    checked(cfg)
    out = Path(HydraConfig.get().runtime.output_dir)
    if cfg.fit_calibration:
        fit_calibrations(cfg, out)
    elif cfg.scale.enabled and cfg.scale.only:
        table = scale_table(cfg, OmegaConf.to_container(cfg.model, resolve=True), _ks(cfg), out)
        (out / "summary.json").write_text(json.dumps(table, indent=1))
    elif cfg.repeats.enabled and cfg.repeats.only:
        (out / "summary.json").write_text(json.dumps(repeats_table(cfg, _ks(cfg), out), indent=1))
    else:
        run(cfg, out)
    print(f"outputs: {out}")


if __name__ == "__main__":
    main()
