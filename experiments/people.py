"""Other people at their own pace: Omniglot handwriting by 20 people per character, and pace.

    python -m experiments.people                  # the test half (Early_Aramaic, Sanskrit)
    python -m experiments.people half=dev         # the dev half, where settings are chosen
    python -m experiments.people sections=[pace]  # one section

Three sections (``sections``), each a markdown table printed and a CSV in the run dir:

- ``pace``: every bundled demonstration and LASA single-shape set (its first demonstration)
  in one library; each re-timed to ``paces`` (and to a pace changing 4× along it), moved,
  cut at ``pace_fractions``: the share committed to its own skill and the completion's shape
  error of the rest (``pace_rows.csv``).
- ``prediction``: single-stroke characters; drawer ``reference``'s drawing is the skill,
  other drawers' drawings the prompts (moved by a random similarity, cut at ``fractions``);
  GeoGP against the replay peer at K = 1, and with K renditions from further drawers against
  MultiReferenceReplay and ProMP (``prediction_rows.csv``; ``people_examples.png``: eight cases).
- ``calibrate`` (dev half only, not run by default): the ``people`` preset's tube
  calibrations, fitted on other people's prompts (``write_bundled=true`` refreshes the
  bundled ones).
- ``recognition``: one library per alphabet, every character from ``recognition_k`` drawers
  from ``reference`` on (joined strokes), prompts from other drawers turned by up to ``max_turn_deg``: GeoGP's
  library with its default open-set rule, and the $1 and $P recognisers
  (``recognition_rows.csv``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from p2a.config import checked

SECTIONS = ("pace", "prediction", "recognition", "calibrate")


@dataclass
class PeopleApp:
    """experiments.people's settings (see the module). ``drawers``: the prompters (None: all 19
    others); ``ks``: rendition counts of the prediction section; ``max_cases``: at most this
    many prediction cases per fraction (None: all), chosen evenly."""

    half: str = "test"
    sections: list[str] = field(default_factory=lambda: list(SECTIONS[:3]))
    fractions: list[float] = field(default_factory=lambda: [0.3, 0.5, 0.7])
    recognition_fractions: list[float] = field(default_factory=lambda: [0.5, 0.9, 1.0])
    paces: list[float] = field(default_factory=lambda: [0.25, 0.33, 0.5, 1.0, 2.0, 3.0, 4.0])
    pace_fractions: list[float] = field(default_factory=lambda: [0.5, 0.9])
    reference: int = 1
    recognition_k: int = 1
    drawers: list[int] | None = None
    ks: list[int] = field(default_factory=lambda: [1, 3])
    max_turn_deg: float = 15.0
    max_cases: int | None = None
    presets: list[str] = field(default_factory=lambda: ["default", "people"])
    # the calibrate section: the prompters it fits on (the dev half only), the preset it fits
    # for, and whether it writes the bundled files (p2a/_calibration/people[_K].json)
    calibration_drawers: list[int] = field(default_factory=lambda: [3, 6, 9, 12, 15, 18])
    calibration_ks: list[int] = field(default_factory=lambda: [1, 2, 3])
    write_bundled: bool = False
    absent: bool = True    # recognition: also libraries with every other character left out
    # recognition: SkillLibrary(rotation_prior=...), chosen on the dev half (0.03: top-1 at 90 %
    # 0.34 -> 0.36 with the people preset; None: fully rotation invariant)
    rotation_prior: float | None = 0.03
    peers: bool = True
    seed: int = 0

    def __post_init__(self):
        if self.half not in ("dev", "test"):
            raise ValueError(f"half must be 'dev' or 'test', got {self.half!r}")
        bad = sorted(set(self.sections) - set(SECTIONS))
        if bad:
            raise ValueError(f"unknown sections {bad}; known: {list(SECTIONS)}")
        if not all(0 < f < 1 for f in self.fractions):
            raise ValueError(f"fractions must lie in (0, 1), got {list(self.fractions)!r}")
        if not all(0 < f <= 1 for f in self.recognition_fractions):
            raise ValueError(f"recognition_fractions must lie in (0, 1], got "
                             f"{list(self.recognition_fractions)!r}")
        if not self.paces or not all(p > 0 for p in self.paces):
            raise ValueError(f"paces must be > 0, got {list(self.paces)!r}")
        if not self.ks or not all(int(k) >= 1 for k in self.ks):
            raise ValueError(f"ks must be rendition counts >= 1, got {list(self.ks)!r}")
        if "calibrate" in self.sections and self.half != "dev":
            raise ValueError("the calibrate section fits on the dev half only: set half=dev")
        from p2a.model.presets import PRESETS

        bad = sorted(set(self.presets) - set(PRESETS))
        if not self.presets or bad:
            raise ValueError(f"presets must name GeoGP presets {sorted(PRESETS)}, got {list(self.presets)!r}")


ConfigStore.instance().store(name="people_schema", node=PeopleApp)


def _fmt(v) -> str:
    if isinstance(v, float):
        return "—" if not np.isfinite(v) else f"{v:.3f}"
    return str(v)


def table(rows: list[dict], columns: list[str]) -> str:
    """A markdown table of ``rows`` with ``columns``."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_fmt(r.get(c, "")) for c in columns) + " |" for r in rows]
    return "\n".join(lines)


def pace_section(cfg) -> tuple[list[dict], str]:
    from p2a import SkillLibrary
    from p2a.bench.people import pace_cases, pace_rows, summarise_pace
    from p2a.datasets import lasa
    from p2a.datasets.demos import demo_names, load_demo

    demos = {n: load_demo(n) for n in demo_names()}
    demos.update({s: lasa.load_shape(s)[0] for s in lasa.shape_names()
                  if not s.startswith(lasa.MIXED_PREFIX)})
    cases = pace_cases(demos, [float(p) for p in cfg.paces], [float(f) for f in cfg.pace_fractions],
                       int(cfg.seed))
    rows = []
    for preset in cfg.presets:
        library = SkillLibrary(model=preset)
        for name, demo in demos.items():
            library.add(name, demo)
        rows += [{"method": f"geogp_{preset}", **r} for r in pace_rows(library, cases)]
    summary = [{"method": m, **r} for m in dict.fromkeys(r["method"] for r in rows)
               for r in summarise_pace([r for r in rows if r["method"] == m])]
    text = (f"Pace: {len(demos)} skills (the bundled demos and LASA's single-shape sets), each "
            f"re-timed, moved and cut at {list(cfg.pace_fractions)}\n"
            + table(summary, ["method", "pace", "cases", "committed", "median_shape_error",
                              "max_shape_error"]))
    return rows, text


def _prediction_methods(k: int, peers: bool, presets) -> dict:
    from p2a import GeoGP, ProcrustesReplay
    from p2a.predictors.base import REPLAY_SETTINGS

    methods = {f"geogp_{p}": (lambda p=p: GeoGP(preset=p)) for p in presets}
    if peers and k == 1:
        methods["replay"] = lambda: ProcrustesReplay(**REPLAY_SETTINGS)
    if peers and k > 1:
        from p2a.predictors.multi_reference_replay import MultiReferenceReplay
        from p2a.predictors.promp import ProMPPeer

        methods["multi_reference_replay"] = lambda: MultiReferenceReplay(**REPLAY_SETTINGS)
        methods["promp"] = ProMPPeer
    return methods


def prediction_section(cfg, data, run_dir: Path) -> tuple[list[dict], str]:
    from p2a.bench.few_shot import _row
    from p2a.bench.people import prediction_cases, rendition_demos

    cases = prediction_cases(data, cfg.half, [float(f) for f in cfg.fractions], int(cfg.reference),
                             None if cfg.drawers is None else list(cfg.drawers), seed=int(cfg.seed))
    if cfg.max_cases:
        cases = [c for f in cfg.fractions for c in _evenly([c for c in cases if c.fraction == f],
                                                           int(cfg.max_cases))]
    rows, shown = [], {}
    examples = {id(c) for c in _evenly(cases, 8)}
    for k in [int(k) for k in cfg.ks]:
        for name, make in _prediction_methods(k, bool(cfg.peers), list(cfg.presets)).items():
            for case in cases:
                demos = rendition_demos(data, case, k) if k > 1 else case.demo
                if k > 1 and len(demos) < k:
                    continue
                row = {"method": name, "alphabet": case.alphabet, "character": case.character}
                try:
                    t0 = time.perf_counter()
                    model = make().fit(demos)
                    pred = model.predict(case.prompt)
                    row.update(_row(pred, case, case.character, k, time.perf_counter() - t0,
                                    (0.5, 0.8, 0.95)))
                    if k == 1 and id(case) in examples:
                        shown.setdefault(id(case), (case, {}))[1][name] = pred
                except ValueError as exc:
                    row.update({"k": k, "case": case.case_id, "fraction": case.fraction,
                                "error": str(exc).splitlines()[0]})
                rows.append(row)
    if shown:
        from p2a.bench.people import plot_examples

        plot_examples(list(shown.values()), run_dir / "people_examples.png")
    return rows, "Prediction, single-stroke characters, other people's prompts\n" + table(
        summarise_prediction(rows), ["method", "k", "fraction", "cases", "errors", "median", "p90",
                                     "max_steps", "wins_vs_peer", "covered_0.95", "width_ratio"])


def _evenly(items: list, n: int) -> list:
    if len(items) <= n:
        return items
    return [items[i] for i in np.linspace(0, len(items) - 1, n).round().astype(int)]


def summarise_prediction(rows: list[dict]) -> list[dict]:
    """Per (method, K, fraction): cases, errors, median / p90 shape error, share stopped at
    max_steps, share of cases where the first GeoGP method beats this row's, mean 95 %
    coverage, median 95 % width ratio (half-width over the median distance to the truth)."""
    by = {}
    for r in rows:
        by.setdefault((r["method"], r["k"], r["fraction"]), []).append(r)
    first = next((r["method"] for r in rows if r["method"].startswith("geogp")), None)
    geogp = {(r["k"], r["case"]): r.get("shape_error") for r in rows if r["method"] == first}
    out = []
    for (method, k, f), part in sorted(by.items(), key=lambda kv: (kv[0][1], kv[0][2],
                                                                    not kv[0][0].startswith("geogp"))):
        ok = [r for r in part if not r.get("error")]
        err = np.array([r["shape_error"] for r in ok], float)
        err = err[np.isfinite(err)]
        row = {"method": method, "k": k, "fraction": f, "cases": len(part), "errors": len(part) - len(ok),
               "median": float(np.median(err)) if len(err) else float("nan"),
               "p90": float(np.quantile(err, 0.9)) if len(err) else float("nan"),
               "max_steps": (float(np.mean([r["stop_reason"] == "max_steps" for r in ok])) if ok
                             else float("nan"))}
        if method != first:
            pairs = [(geogp.get((k, r["case"])), r["shape_error"]) for r in ok]
            pairs = [(a, b) for a, b in pairs if a is not None and np.isfinite(a) and np.isfinite(b)]
            row["wins_vs_peer"] = float(np.mean([a < b for a, b in pairs])) if pairs else float("nan")
        cov = [r["covered_0.95"] for r in ok if "covered_0.95" in r]
        wid = [r["width_ratio"] for r in ok if "width_ratio" in r]
        row["covered_0.95"] = float(np.mean(cov)) if cov else float("nan")
        row["width_ratio"] = float(np.median(wid)) if wid else float("nan")
        out.append(row)
    return out


def _open_set_of(preset: str) -> str:
    """The bundled open-set rule a library of ``preset`` skills uses: its own where one was
    fitted for its scores (``people``), else the default."""
    from p2a.skills.open_set import load_open_set

    try:
        load_open_set(preset)
        return preset
    except ValueError:
        return "default"


def recognition_section(cfg, data) -> tuple[list[dict], str]:
    from p2a import SkillLibrary
    from p2a.bench.people import recognition_cases, recognition_rows, split_characters, summarise_recognition

    turn = np.deg2rad(float(cfg.max_turn_deg))
    per_alphabet = recognition_cases(data, cfg.half, [float(f) for f in cfg.recognition_fractions],
                                     int(cfg.reference), int(cfg.recognition_k),
                                     None if cfg.drawers is None else list(cfg.drawers),
                                     seed=int(cfg.seed), max_turn=turn)
    rows = []
    for alphabet, skills, prompts in per_alphabet:
        known, left_out = split_characters(list(skills))
        for preset in cfg.presets:
            rule = _open_set_of(preset)
            library = SkillLibrary(model=preset, open_set=rule, rotation_prior=cfg.rotation_prior)
            for name, renditions in skills.items():
                library.add(name, renditions if len(renditions) > 1 else renditions[0])
            rows += [{"method": f"geogp_{preset}", **r}
                     for r in recognition_rows(library.classify, alphabet, prompts)]
            if cfg.absent:   # every other character left out: its prompts can only be wrong
                library = SkillLibrary(model=preset, open_set=rule, rotation_prior=cfg.rotation_prior)
                for name in known:
                    renditions = skills[name]
                    library.add(name, renditions if len(renditions) > 1 else renditions[0])
                rows += [{"method": f"geogp_{preset}", **r} for r in recognition_rows(
                    library.classify, alphabet, [p for p in prompts if p["character"] in left_out],
                    absent=set(left_out))]
        if cfg.peers:
            from p2a.skills.dollar import DollarOne, DollarP

            for name, rec in (("$1", DollarOne(rotation_invariant=False)), ("$P", DollarP())):
                for character, renditions in skills.items():
                    for r in renditions:
                        rec.add(character, r)
                rows += [{"method": name, **r} for r in recognition_rows(rec.classify, alphabet, prompts)]
    text = (f"Recognition: one library per alphabet ({', '.join(a for a, _, _ in per_alphabet)}), "
            f"K = {cfg.recognition_k} from drawer {cfg.reference} on, prompts from other drawers turned by "
            f"up to {cfg.max_turn_deg:g}°\n"
            + table(summarise_recognition(rows), ["method", "fraction", "absent", "prompts", "errors",
                                                 "top1", "correct", "wrong", "unknown", "ambiguous"]))
    return rows, text


def calibrate_section(cfg, data, run_dir: Path) -> tuple[list[dict], str]:
    """Tube calibrations for the ``people`` preset fitted on the dev half's prediction cases
    (prompters ``calibration_drawers``): ``people`` for K = 1, ``people_<K>`` for K ≥ 2,
    written into the run dir (and, with ``write_bundled``, into ``p2a/_calibration``)."""
    from p2a import GeoGP
    from p2a.bench.people import prediction_cases, rendition_demos
    from p2a.uncertainty import fit_calibration

    cases = prediction_cases(data, "dev", [0.2, 0.3, 0.4, 0.5, 0.6, 0.7], int(cfg.reference),
                             list(cfg.calibration_drawers), seed=int(cfg.seed) + 1)
    rows = []
    for k in [int(k) for k in cfg.calibration_ks]:
        records = []
        for case in cases:
            demos = rendition_demos(data, case, k) if k > 1 else case.demo
            if k > 1 and len(demos) < k:
                continue
            pred = GeoGP(preset="people").fit(demos).predict(case.prompt)
            if pred.steps and pred.tube_inputs is not None:
                records.append({"inputs": pred.tube_inputs, "positions": pred.positions,
                                "truth": case.truth})
        name = "people" if k == 1 else f"people_{k}"
        cal = fit_calibration(records, name, {
            "fitted_on": "Omniglot dev half (Greek, Japanese_(katakana), Latin): single-stroke "
                         "characters, drawer 1 the skill (K >= 2: the next drawers), other "
                         "drawers' prompts, moved", "drawers": list(cfg.calibration_drawers),
            "k": k, "fractions": [0.2, 0.3, 0.4, 0.5, 0.6, 0.7], "cases": len(records)})
        _write_fitted(cal.to_dict(), run_dir / f"{name}.json",
                      ("p2a._calibration", f"{name}.json") if cfg.write_bundled else None)
        rows.append({"calibration": name, "k": k, "cases": len(records)})
    rule = fit_people_open_set(cfg, data)
    _write_fitted(rule.to_dict(), run_dir / "people_open_set.json",
                  ("p2a._open_set", "people.json") if cfg.write_bundled else None)
    rows.append({"calibration": "open set: people", "k": 1, "cases": rule.info["prompts"]})
    return rows, "Tube calibrations and the open-set rule fitted on the dev half\n" + table(
        rows, ["calibration", "k", "cases"])


def _write_fitted(fitted: dict, run_file: Path, bundled: tuple[str, str] | None) -> None:
    """``fitted`` as JSON into the run dir and, with ``bundled`` (package, file name), over the
    bundled file of that package (atomically; in the checkout or an installed wheel alike)."""
    import json
    from importlib import resources

    text = json.dumps(fitted, indent=1)
    run_file.write_text(text)
    if bundled is not None:
        from p2a.atomic import atomic_open

        package, name = bundled
        with atomic_open(Path(str(resources.files(package))) / name) as fh:
            fh.write(text.encode())


#: matched-fraction bands of the people open-set rule (as the bundled LASA rule's)
OPEN_SET_EDGES = [0.0, 0.25, 0.4, 0.55, 0.7, 0.85, 1.0]


def fit_people_open_set(cfg, data):
    """The open-set rule of a ``people`` library, from the dev half: in each alphabet every
    other character is left out of a library of the rest (and then the other way round), and
    the best scores of the left-out characters' prompts (prompters ``calibration_drawers``, cut
    at 30–100 %) set each band's threshold at their 2 % quantile."""
    from p2a import SkillLibrary
    from p2a.bench.people import recognition_cases, split_characters
    from p2a.skills.open_set import fit_open_set

    absent = []
    for _, skills, prompts in recognition_cases(data, "dev", [0.3, 0.5, 0.7, 0.9, 1.0], int(cfg.reference),
                                                1, list(cfg.calibration_drawers), seed=int(cfg.seed) + 1,
                                                max_turn=np.deg2rad(float(cfg.max_turn_deg))):
        for known, left_out in (split_characters(list(skills)), split_characters(list(skills))[::-1]):
            library = SkillLibrary(model="people", open_set=None)
            for name in known:
                library.add(name, skills[name][0])
            for p in prompts:
                if p["character"] in left_out:
                    c = library.classify(p["prompt"])
                    absent.append((c.scores[c.best], c.matched_fraction))
    return fit_open_set(absent, OPEN_SET_EDGES, 0.02, "people", {
        "fitted_on": "Omniglot dev half: each alphabet's characters alternately left out of a "
                     "library of the others, prompts of other drawers", "preset": "people",
        "drawers": list(cfg.calibration_drawers)})


@hydra.main(config_path="../conf", config_name="people", version_base=None)
def main(cfg: DictConfig) -> None:
    from p2a.bench.summary import write_csv
    from p2a.datasets.omniglot import load_omniglot

    try:
        checked(cfg)
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from None
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    data = load_omniglot() if {"prediction", "recognition", "calibrate"} & set(cfg.sections) else None
    print(f"experiments.people, {cfg.half} half: {OmegaConf.to_container(cfg.sections)}")
    for section in cfg.sections:
        rows, text = {"pace": lambda: pace_section(cfg),
                      "prediction": lambda: prediction_section(cfg, data, run_dir),
                      "recognition": lambda: recognition_section(cfg, data),
                      "calibrate": lambda: calibrate_section(cfg, data, run_dir)}[section]()
        write_csv(run_dir / f"{section}_rows.csv", [{k: v for k, v in r.items() if k != "prompt"}
                                                    for r in rows])
        print(text, flush=True)
    print(f"outputs: {run_dir}")


if __name__ == "__main__":
    main()
