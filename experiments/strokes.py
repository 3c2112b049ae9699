"""Drawings of several strokes: exact copies, other drawers and recognition (p2a.bench.strokes).

    python -m experiments.strokes                      # the test half (Early_Aramaic, Sanskrit)
    python -m experiments.strokes half=dev             # the dev half, where settings are chosen
    python -m experiments.strokes sections=[exact] limit=5

Three sections (``sections``), each a markdown table printed, its rows and its summary as
CSVs in the run dir and all tables in ``summary.md``:

- ``exact``: each multi-stroke template drawing of the half's Omniglot characters (and its
  pen-lift words), moved, cut at ``fractions`` of its inked length and at each lift; GeoGP
  fitted on the drawing itself. The stroke-by-stroke shape error of the rest and whether
  the stroke count is right (``exact_rows.csv``). Goals: median ≤ 0.001, worst ≤ 0.01,
  stroke count right ≥ 99 %.
- ``people``: the template drawing is the skill (K = 1; K = ``k`` with the next drawers),
  the Omniglot drawings of the remaining drawers the prompts (moved, cut at ``fractions``);
  the joined shape error of the rest for GeoGP at K = 1 and K = ``k`` and for replay of the
  joined stroke (``people_rows.csv``). Goals: K = 1 ≤ 0.8 × replay, K = 3 ≤ 0.7 × K = 1.
- ``recognition``: one library per alphabet of its template drawings, every other drawer's
  drawing a prompt (turned by at most ``max_turn_deg``, cut at ``recognition_fractions``):
  GeoGP on drawings, GeoGP on joined strokes and $P on the strokes (``recognition_rows.csv``).
  Goal: top-1 ≥ 0.90 on drawings.

Every case's failure is a row with an ``error`` column, counted in the summary (and never
correct). Randomness is a pure function of ``seed`` and the case's names, so runs side by side
(``-m`` with ``threads=1``) give the rows a single run gives.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import hydra
import numpy as np
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from p2a.config import checked

SECTIONS = ("exact", "people", "recognition")


@dataclass
class StrokesApp:
    """experiments.strokes's settings (see the module). ``limit``: the first this many
    characters of each alphabet (None: all); ``drawers``: the prompters (None: all others);
    ``same_strokes``: people prompts only from drawings of as many strokes as the skill's;
    ``preset``: GeoGP's for exact and people, ``recognition_preset`` the libraries'."""

    half: str = "test"
    sections: list[str] = field(default_factory=lambda: list(SECTIONS))
    fractions: list[float] = field(default_factory=lambda: [0.3, 0.5, 0.7])
    lifts: bool = True
    words: bool = True
    recognition_fractions: list[float] = field(default_factory=lambda: [0.5, 0.9, 1.0])
    reference: int = 1
    k: int = 3
    drawers: list[int] | None = None
    # the recognition section's prompters (None: all 19 others): a library of drawings
    # classifies in about 0.15 s, so all of them take the dev half some 15 minutes
    recognition_drawers: list[int] | None = field(default_factory=lambda: [3, 7, 11, 15, 19])
    limit: int | None = None
    same_strokes: bool = True
    preset: str = "people"
    recognition_preset: str = "people"
    max_turn_deg: float = 15.0
    rotation_prior: float | None = 0.03
    peers: bool = True
    progress: bool = True
    # each fit tried first in a forked child, so that one that crashes the process (a fault in
    # native code) is a recorded error, not the run's end
    isolate_fits: bool = True
    threads: int = 1
    seed: int = 0

    def __post_init__(self):
        from p2a.model.presets import PRESETS

        if self.half not in ("dev", "test"):
            raise ValueError(f"half must be 'dev' or 'test', got {self.half!r}")
        bad = sorted(set(self.sections) - set(SECTIONS))
        if bad or not self.sections:
            raise ValueError(f"unknown sections {bad}; known: {list(SECTIONS)}")
        if not self.fractions or not all(0 < f < 1 for f in self.fractions):
            raise ValueError(f"fractions must lie in (0, 1), got {list(self.fractions)!r}")
        if not self.recognition_fractions or not all(0 < f <= 1 for f in self.recognition_fractions):
            raise ValueError(f"recognition_fractions must lie in (0, 1], got "
                             f"{list(self.recognition_fractions)!r}")
        if int(self.k) < 2:
            raise ValueError(f"k must be a rendition count >= 2, got {self.k!r}")
        if self.limit is not None and int(self.limit) < 1:
            raise ValueError(f"limit must be >= 1 characters per alphabet, got {self.limit!r}")
        if not 1 <= int(self.reference) <= 20:
            raise ValueError(f"reference must be a drawer 1-20, got {self.reference!r}")
        for name in ("preset", "recognition_preset"):
            if getattr(self, name) not in PRESETS:
                raise ValueError(f"{name} must name a GeoGP preset {sorted(PRESETS)}, got "
                                 f"{getattr(self, name)!r}")


ConfigStore.instance().store(name="strokes_schema", node=StrokesApp)


def _fmt(v) -> str:
    if isinstance(v, float):
        return "—" if np.isnan(v) else ("inf" if np.isinf(v) else f"{v:.4g}")
    return str(v)


def table(rows: list[dict], columns: list[str]) -> str:
    """A markdown table of ``rows`` with ``columns``."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_fmt(r.get(c, "")) for c in columns) + " |" for r in rows]
    return "\n".join(lines)


def _bar(items, cfg, what: str):
    from tqdm import tqdm

    return tqdm(items, desc=what, disable=not cfg.progress, leave=False)


def _crashes(make, demo) -> str | None:
    """Whether ``make().fit(demo)`` kills the process (a fault in native code, which no
    ``except`` catches): tried first in a forked child; a line saying how, or None."""
    import multiprocessing

    def body():
        try:
            make().fit(demo)
        except Exception:   # an ordinary failure: the parent's own fit records it
            pass

    child = multiprocessing.get_context("fork").Process(target=body)
    child.start()
    child.join()
    return None if child.exitcode == 0 else f"fit crashed the process (exit code {child.exitcode})"


def _fit(make, demo, isolate: bool = True):
    """``make().fit(demo)``, or the exception it raised (recorded in the case's rows); with
    ``isolate`` a fit that would crash the process (:func:`_crashes`) is not run here."""
    try:
        crash = _crashes(make, demo) if isolate else None
        if crash:
            raise RuntimeError(crash)
        return make().fit(demo)
    except Exception as exc:   # a row's error, never the run's end
        return exc


def _opt(values):
    return None if values is None else list(values)


def exact_section(cfg, data) -> tuple[list[dict], list[dict], str]:
    from p2a import GeoGP
    from p2a.bench.strokes import exact_cases, exact_row, summarise_exact

    cases = exact_cases(data, cfg.half, [float(f) for f in cfg.fractions], bool(cfg.lifts),
                        int(cfg.reference), limit=cfg.limit, words=bool(cfg.words), seed=int(cfg.seed))
    rows, models = [], {}
    for case in _bar(cases, cfg, "exact"):
        key = (case.alphabet, case.character, case.drawer)
        if key not in models:
            # one skill at a time
            models = {key: _fit(lambda: GeoGP(preset=cfg.preset), case.demo, cfg.isolate_fits)}
        rows.append(exact_row(models[key], case))
    summary = summarise_exact(rows)
    drawings = len({(r["alphabet"], r["character"]) for r in rows})
    text = (f"Exact copies: {drawings} drawings of several strokes, "
            f"moved, cut at {list(cfg.fractions)} and at each lift; GeoGP ({cfg.preset})\n"
            + table(summary, ["group", "cases", "errors", "median", "p90", "worst", "strokes_right",
                              "goals_met"]))
    return rows, summary, text


def _people_models(cfg, data, case) -> dict:
    """The fitted predictors of ``case``'s skill: GeoGP at K = 1 and K = ``k`` (where the
    character has k renditions), replay of the template's joined stroke."""
    from p2a import GeoGP, ProcrustesReplay
    from p2a.bench.strokes import RATE, case_renditions
    from p2a.predictors.base import REPLAY_SETTINGS

    iso = bool(cfg.isolate_fits)
    models = {"geogp_k1": _fit(lambda: GeoGP(preset=cfg.preset), case.demo, iso)}
    renditions = case_renditions(data, case, int(cfg.k))
    if len(renditions) == int(cfg.k):
        models[f"geogp_k{int(cfg.k)}"] = _fit(lambda: GeoGP(preset=cfg.preset), renditions, iso)
    if cfg.peers:
        tpl = data.drawings(alphabet=case.alphabet, character=case.character, drawer=case.reference)[0]
        models["replay"] = _fit(lambda: ProcrustesReplay(**REPLAY_SETTINGS), tpl.joined(RATE), iso)
    return models


def people_section(cfg, data) -> tuple[list[dict], list[dict], str]:
    from p2a.bench.strokes import people_cases, people_rows, summarise_people

    cases = people_cases(data, cfg.half, [float(f) for f in cfg.fractions], int(cfg.reference), int(cfg.k),
                         _opt(cfg.drawers), limit=cfg.limit, same_strokes=bool(cfg.same_strokes),
                         seed=int(cfg.seed))
    rows, models, key = [], {}, None
    for case in _bar(cases, cfg, "people"):
        if (case.alphabet, case.character) != key:
            key, models = (case.alphabet, case.character), _people_models(cfg, data, case)
        rows += people_rows(models, case)
    summary = summarise_people(rows)
    k = int(cfg.k)
    cols = ["fraction", "cases", "median_geogp_k1", f"median_geogp_k{k}", "median_replay",
            "errors_geogp_k1", f"errors_geogp_k{k}", "errors_replay", "k1_vs_replay",
            "wins_k1_vs_replay", "goal_k1_vs_replay", "paired_k3_vs_k1", "k3_vs_k1", "wins_k3_vs_k1",
            "goal_k3_vs_k1"]
    text = (f"Other drawers' drawings of several strokes (Omniglot), cut at {list(cfg.fractions)}; joined "
            f"shape error of the rest, GeoGP ({cfg.preset}) at K = 1 and K = {k} against replay\n"
            + table(summary, cols))
    return rows, summary, text


def _open_set_rule(preset: str) -> str:
    """The bundled open-set rule named after ``preset`` where there is one, else the default."""
    from p2a.skills.open_set import load_open_set

    try:
        load_open_set(preset)
    except ValueError:
        return "default"
    return preset


def _safe(classify):
    """``classify`` with any failure a ``ValueError`` (what recognition_rows records)."""
    def run(prompt):
        try:
            return classify(prompt)
        except ValueError:
            raise
        except Exception as exc:   # a row's error, never the run's end
            raise ValueError(f"{type(exc).__name__}: {exc}") from exc
    return run


def _recognisers(cfg, templates: dict) -> dict:
    """name -> (classify, which prompt it reads, skills it holds): GeoGP libraries of the
    template drawings and of their joined strokes, and $P of their strokes (a template whose
    fit fails or crashes is left out: ``skills`` < ``characters`` in the rows)."""
    from p2a import GeoGP, SkillLibrary
    from p2a.bench.strokes import RATE, drawing_of

    preset = cfg.recognition_preset
    rule = _open_set_rule(preset)
    out = {}
    for name, as_demo in ((f"geogp_{preset}_strokes", lambda d: drawing_of(d, RATE)),
                          (f"geogp_{preset}_joined", lambda d: d.joined(RATE))):
        lib = SkillLibrary(model=preset, open_set=rule, rotation_prior=cfg.rotation_prior)
        for character, d in templates.items():
            demo = as_demo(d)
            try:   # a skill that cannot be fitted is left out: its prompts can only be wrong
                if not (cfg.isolate_fits and _crashes(lambda: GeoGP(preset=preset), demo)):
                    lib.add(character, demo)
            except Exception:
                continue
        out[name] = (_safe(lib.classify), "joined" if name.endswith("joined") else "prompt", len(lib.names))
    if cfg.peers:
        from p2a.skills.dollar import DollarP

        rec = DollarP()
        for character, d in templates.items():
            rec.add(character, list(d.strokes(RATE)))
        out["$P"] = (_safe(lambda p: rec.classify(list(p.strokes))), "prompt", len(templates))
    return out


def recognition_section(cfg, data) -> tuple[list[dict], list[dict], str]:
    from p2a.bench.people import recognition_rows
    from p2a.bench.strokes import recognition_cases, summarise_recognition

    per_alphabet = recognition_cases(data, cfg.half, [float(f) for f in cfg.recognition_fractions],
                                     int(cfg.reference), _opt(cfg.recognition_drawers), limit=cfg.limit,
                                     max_turn=np.deg2rad(float(cfg.max_turn_deg)), seed=int(cfg.seed))
    rows = []
    for alphabet, templates, prompts in _bar(per_alphabet, cfg, "recognition"):
        for method, (classify, reads, skills) in _recognisers(cfg, templates).items():
            given = [{**p, "prompt": p[reads]} for p in prompts]
            for r, p in zip(recognition_rows(classify, alphabet, given), prompts):
                rows.append({"method": method, **r, "drawer": p["drawer"], "strokes": p["strokes"],
                             "template_strokes": templates[p["character"]].n_strokes,
                             "characters": len(templates), "skills": skills})
    summary = summarise_recognition(rows)
    names = ", ".join(f"{a} ({len(t)})" for a, t, _ in per_alphabet)
    short = sorted({(r["method"], r["alphabet"], r["characters"] - r["skills"]) for r in rows
                    if r["skills"] < r["characters"]})
    if short:
        names += "; skills left out (fit failed): " + ", ".join(f"{m} {a}: {n}" for m, a, n in short)
    text = (f"Recognition: one library per alphabet of its drawings of several strokes ({names}), "
            f"prompts from the other drawers turned by up to {cfg.max_turn_deg:g}°\n"
            + table(summary, ["method", "fraction", "prompts", "errors", "top1", "top1_same", "correct",
                              "wrong", "unknown", "ambiguous", "goal"]))
    return rows, summary, text


def _limit_threads(n: int):
    import torch
    from threadpoolctl import threadpool_limits

    torch.set_num_threads(max(1, int(n)))
    return threadpool_limits(max(1, int(n)))


def run(cfg: DictConfig, out: Path) -> dict:
    """Every section of ``cfg.sections`` into ``out``: ``<section>_rows.csv``,
    ``<section>_summary.csv``, and all the tables in ``summary.md`` (printed too). Returns
    section -> its summary rows."""
    from p2a.bench.summary import write_csv
    from p2a.datasets.omniglot import load_omniglot

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    limits = _limit_threads(cfg.threads)
    data = load_omniglot()
    print(f"experiments.strokes, {cfg.half} half: {OmegaConf.to_container(cfg.sections)}", flush=True)
    texts, results = [f"# Drawings of several strokes, {cfg.half} half\n"], {}
    for section in cfg.sections:
        rows, summary, text = {"exact": exact_section, "people": people_section,
                               "recognition": recognition_section}[section](cfg, data)
        write_csv(out / f"{section}_rows.csv", rows)
        write_csv(out / f"{section}_summary.csv", summary)
        texts.append(text + "\n")
        results[section] = summary
        print(text, flush=True)
    (out / "summary.md").write_text("\n".join(texts))
    (out / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    limits.unregister()
    print(f"outputs: {out}")
    return results


@hydra.main(config_path="../conf", config_name="strokes", version_base=None)
def main(cfg: DictConfig) -> None:
    try:
        checked(cfg)
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from None
    run(cfg, Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    main()
