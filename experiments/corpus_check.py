"""The exact-prefix study on the shape corpus (p2a.bench.exact_prefix), one table per half.

    python -m experiments.corpus_check                 # GeoGP() on both halves
    python -m experiments.corpus_check half=dev        # the half settings are chosen on
    python -m experiments.corpus_check corpus=space    # the 3-D corpus (p2a.datasets.space_corpus)
    python -m experiments.corpus_check rate=2          # prompts drawn twice as fast
    python -m experiments.corpus_check corpus=compound # words, sequences, 2 000-20 000 samples

Writes rows.csv and summary.json into the run dir and prints a markdown table by kind; the
compound corpus also draws its first word completed from half of it (completion.png).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from p2a.config import checked

CORPORA = ("compound", "planar", "space")


@dataclass
class CorpusCheckApp:
    """experiments.corpus_check's settings. ``model``: GeoGP() (the project's best settings);
    ``corpus``: planar (p2a.datasets.corpus) | space (p2a.datasets.space_corpus, 3-D) |
    compound (p2a.datasets.compound_corpus); ``half``: dev | test | None (both); ``rate``:
    prompt and truth redrawn this many times as fast (p2a.bench.tempo)."""

    model: Any = field(default_factory=lambda: {"_target_": "p2a.GeoGP"})
    corpus: str = "planar"
    half: str | None = None
    fractions: list[float] = field(default_factory=lambda: [0.3, 0.5, 0.7])
    rate: float = 1.0
    seed: int = 0

    def __post_init__(self):
        if self.corpus not in CORPORA:
            raise ValueError(f"corpus must be one of {sorted(CORPORA)}, got {self.corpus!r}")
        if self.half not in (None, "dev", "test"):
            raise ValueError(f"half must be dev, test or null, got {self.half!r}")


ConfigStore.instance().store(name="corpus_check_schema", node=CorpusCheckApp)


def run(cfg: DictConfig, out: Path) -> dict:
    from hydra.utils import instantiate

    from p2a.bench.exact_prefix import exact_prefix_rows, summarise
    from p2a.datasets.compound_corpus import COMPOUND_KINDS, compound_corpus
    from p2a.datasets.corpus import KINDS, corpus
    from p2a.datasets.space_corpus import SPACE_KINDS, space_corpus

    node = OmegaConf.to_container(cfg.model, resolve=True)
    corpora = {"planar": (corpus, KINDS), "space": (space_corpus, SPACE_KINDS),
               "compound": (lambda seed, half: compound_corpus(half=half), COMPOUND_KINDS)}
    build, kinds = corpora[cfg.corpus]
    shapes = build(seed=int(cfg.seed), half=cfg.half)
    rows = exact_prefix_rows(lambda: instantiate(node, _convert_="all"), shapes,
                             list(cfg.fractions), seed=int(cfg.seed), rate=float(cfg.rate))
    with open(out / "rows.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    summary = {"all": summarise(rows)}
    for half in ("dev", "test"):
        part = [r for r in rows if r["half"] == half]
        if part:
            summary[half] = summarise(part)
    for kind in kinds:
        part = [r for r in rows if r["kind"] == kind]
        if part:
            summary[kind] = summarise(part)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print("| set | cases | median shape error | worst | worst stop | ≤ 2 % | stop ≤ 3 % | worst length |")
    print("|---|---|---|---|---|---|---|---|")
    for name, s in summary.items():
        print(f"| {name} | {s['cases']} | {100 * s['median_shape_error']:.3f} % | "
              f"{100 * s['worst_shape_error']:.2f} % | {100 * s['worst_stop_error']:.2f} % | "
              f"{s['within_2pct']} | {s['stop_within_3pct']} | {100 * s['worst_length_error']:.2f} % |")
    if cfg.corpus == "compound":   # one word completed, for the docs
        from p2a.bench.exact_prefix import plot_completion

        word = next((x for x in shapes if x.kind == "word"), None)
        if word is not None:
            plot_completion(lambda: instantiate(node, _convert_="all"), word, 0.5, out / "completion.png")
    bad = [r for r in rows if not (r["shape_error"] <= 0.02 and r["stop_error"] <= 0.03)]
    for r in bad:
        print(f"missed: {r['shape']} ({r['kind']}, {r['half']}) f={r['fraction']:g}: shape "
              f"{100 * r['shape_error']:.1f} %, stop {100 * r['stop_error']:.1f} %, {r['stop_reason']}")
    return summary


@hydra.main(config_path="../conf", config_name="corpus_check", version_base=None)
def main(cfg: DictConfig) -> None:
    checked(cfg)
    out = Path(HydraConfig.get().runtime.output_dir)
    run(cfg, out)
    print(f"outputs: {out}")


if __name__ == "__main__":
    main()
