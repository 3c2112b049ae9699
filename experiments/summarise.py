"""Merge benchmark jobs (a multirun, several shards, several runs) into one report.

    python -m experiments.summarise inputs=[multirun/benchmark/<date>]
    python -m experiments.summarise inputs=[outputs/benchmark/a,outputs/benchmark/b]

Finds every ``cases.csv``, ``classification.csv`` and ``gallery.json`` under the inputs and
writes ``cases.csv``, ``classification.csv``, ``summary.md``, ``results.json``,
``error_vs_fraction.png``, ``classification_vs_fraction.png`` and ``gallery.png`` into the
run dir. A (method, case) found twice keeps the later file's row.

It also checks that the inputs are whole (:mod:`p2a.bench.sweeps`): every shard of each
sharded job, every job of each multirun. What is missing is named in ``summary.md``'s "Jobs
and shards" section and ``jobs.json``, with the command that reruns only those shards; the
app then fails (``require_complete=false``: it does not), after writing the merge of what
is there.

A takeover sweep (``python -m experiments.takeover -m scenario=passive,active ...``: a
``metrics.json`` per job, no ``cases.csv``) is summarised into ``takeover.csv`` and
``summary.md``: one row per job with its outcome, error, coverage, tracking, latency and
skill, and the jobs that left no ``metrics.json`` named with the command that reruns them.
Inputs with neither end the app with one ``error:`` line (exit status 2).
"""

from __future__ import annotations

import logging
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import hydra
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.utils import to_absolute_path
from omegaconf import DictConfig, OmegaConf


@dataclass
class SummariseApp:
    """experiments.summarise's settings. ``inputs``: folders or files (required);
    ``require_complete``: fail (after writing the merge) when a job's or shard's results are
    missing; ``readme_snippet``: also write readme_snippet.md, the tables + the commands that
    made them."""

    inputs: Any = "???"
    title: str = "LASA benchmark (cross-demo protocol)"
    require_complete: bool = True
    readme_snippet: bool = True


ConfigStore.instance().store(name="summarise_schema", node=SummariseApp)

log = logging.getLogger(__name__)

#: the benchmark's title (conf/summarise.yaml); a takeover sweep is titled TAKEOVER_TITLE then
BENCHMARK_TITLE = "LASA benchmark (cross-demo protocol)"
TAKEOVER_TITLE = "Takeover sweep"


def _rel(path) -> str:
    p = Path(path).resolve()
    try:
        return str(p.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)


def _app_of(hydra_yaml: Path) -> str:
    """The app a run's or multirun's Hydra config names (``hydra.job.name``), benchmark if none."""
    try:
        name = str(OmegaConf.load(hydra_yaml).hydra.job.name)
    except Exception:  # noqa: BLE001 - not readable: the benchmark, as before
        return "experiments.benchmark"
    return f"experiments.{name}" if name in ("benchmark", "takeover") else "experiments.benchmark"


def commands_used(inputs: list[Path]) -> list[str]:
    """The command lines that made the inputs: one per multirun (from its ``multirun.yaml``),
    one per single run outside a multirun (from its ``.hydra/overrides.yaml``)."""
    out, sweeps = [], []
    for root in inputs:
        root = Path(root)
        here = [root / "multirun.yaml"] if (root / "multirun.yaml").is_file() else []
        for p in sorted({*here, *root.rglob("multirun.yaml")}):
            try:
                ov = OmegaConf.load(p).hydra.overrides.task
            except Exception:  # noqa: BLE001 - a broken file just is not listed
                continue
            sweeps.append(p.parent.resolve())
            out.append(f"python -m {_app_of(p)} -m " + " ".join(str(o) for o in ov))
    for root in inputs:
        for p in sorted(Path(root).rglob("overrides.yaml")):
            if any(s in p.resolve().parents for s in sweeps):
                continue
            try:
                ov = OmegaConf.to_container(OmegaConf.load(p))
            except Exception:  # noqa: BLE001
                continue
            out.append(f"python -m {_app_of(p.parent / 'hydra.yaml')} "
                       + " ".join(str(o) for o in ov))
    return out


class IncompleteSweep(RuntimeError):
    """The inputs lack some jobs' or shards' results (named in the message)."""


def run(inputs: list, out: Path, title: str = "LASA benchmark", snippet: bool = True,
        require_complete: bool = False) -> dict:
    from p2a.bench.summary import (
        find_outputs,
        markdown,
        merge_galleries,
        merge_rows,
        write_csv,
        write_json,
        write_report,
    )
    from p2a.bench.sweeps import status_markdown, sweep_status

    roots = [Path(p) for p in inputs]
    missing = [str(p) for p in roots if not p.exists()]
    if missing:
        raise FileNotFoundError(f"summarise inputs not found: {missing}")
    case_files = find_outputs(roots, "cases.csv")
    if not case_files:
        from p2a.bench.summary import is_takeover_metrics

        takeovers = [p for p in find_outputs(roots, "metrics.json") if is_takeover_metrics(p)]
        if takeovers:
            return summarise_takeovers(roots, takeovers, out,
                                       TAKEOVER_TITLE if title == BENCHMARK_TITLE else title,
                                       snippet, require_complete)
        raise FileNotFoundError(
            f"nothing to summarise under {', '.join(str(r) for r in roots)}: no cases.csv "
            "(an experiments.benchmark run) and no metrics.json of an experiments.takeover run")
    class_files = find_outputs(roots, "classification.csv")
    rows = merge_rows(case_files)
    class_rows = merge_rows(class_files)
    gallery = merge_galleries(find_outputs(roots, "gallery.json"))
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "cases.csv", rows)
    if class_rows:
        write_csv(out / "classification.csv", class_rows)
    agg = write_report(out, rows, class_rows, gallery, title=title)
    status = sweep_status(roots, case_files)
    section = status_markdown(status)
    if section:
        head, _, rest = (out / "summary.md").read_text().partition("\n")
        (out / "summary.md").write_text(f"{head}\n\n{section}{rest}")
    write_json(out / "jobs.json", status)
    log.info("merged %d case rows from %d files, %d classification rows; %s", len(rows),
             len(case_files), len(class_rows), out / "summary.md")
    if snippet:
        cmds = commands_used(roots)
        text = markdown(agg, title).split("\n", 1)[1]
        block = "\n".join(["```bash", *cmds, "python -m experiments.summarise inputs=["
                           + ",".join(_rel(r) for r in inputs) + "]", "```"])
        (out / "readme_snippet.md").write_text(
            f"## {title}\n\nMade with:\n\n{block}\n{text}")
    _incomplete(status, out, require_complete)
    return {"rows": len(rows), "files": [str(p) for p in case_files], "aggregate": agg,
            "status": status}


def _incomplete(status: dict, out: Path, require_complete: bool) -> None:
    """Log (and with ``require_complete`` raise) what the inputs lack."""
    if status["complete"]:
        return
    what = [f"job {j['num']} of {j['sweep']} ({' '.join(j['overrides'])}): "
            f"{j.get('state', j['status'])}" + (f" [SLURM {j['slurm_job']}]" if "slurm_job" in j else "")
            for j in status["failed"] if not j["resolved"]]
    what += [f"{g['method']}: shards {g['missing']} of {g['count']}"
             for g in status["groups"] if g["missing"]]
    msg = ("the inputs are incomplete: " + "; ".join(what) + ". Rerun only those: "
           + " && ".join(status["rerun"]) + f" (see {out / 'summary.md'})")
    log.error(msg)
    if require_complete:
        raise IncompleteSweep(msg)


def summarise_takeovers(roots: list[Path], files: list[Path], out: Path,
                        title: str = TAKEOVER_TITLE, snippet: bool = True,
                        require_complete: bool = False) -> dict:
    """A takeover sweep's table: ``takeover.csv``, ``summary.md`` (with the jobs that left no
    ``metrics.json``), ``jobs.json`` and, with ``snippet``, ``readme_snippet.md``."""
    from p2a.bench.summary import takeover_markdown, takeover_rows, write_csv, write_json
    from p2a.bench.sweeps import status_markdown, sweep_status

    rows = takeover_rows(files)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "takeover.csv", rows)
    status = sweep_status(roots, files, output="metrics.json", app="experiments.takeover")
    table = takeover_markdown(rows, title)
    head, _, rest = table.partition("\n")
    section = status_markdown(status)
    (out / "summary.md").write_text(f"{head}\n\n{section}{rest}" if section else table)
    write_json(out / "jobs.json", status)
    log.info("summarised %d takeover jobs; %s", len(rows), out / "summary.md")
    if snippet:
        block = "\n".join(["```bash", *commands_used(roots), "python -m experiments.summarise "
                           "inputs=[" + ",".join(_rel(r) for r in roots) + "]", "```"])
        (out / "readme_snippet.md").write_text(
            f"## {title}\n\nMade with:\n\n{block}\n{rest}")
    _incomplete(status, out, require_complete)
    return {"rows": len(rows), "files": [str(p) for p in files], "takeover": rows,
            "status": status}


@hydra.main(config_path="../conf", config_name="summarise", version_base=None)
def main(cfg: DictConfig) -> None:
    inputs = cfg.inputs if OmegaConf.is_list(cfg.inputs) else [cfg.inputs]
    inputs = [to_absolute_path(str(p)) for p in inputs]
    try:
        run(inputs, Path(HydraConfig.get().runtime.output_dir), cfg.title, cfg.readme_snippet,
            bool(cfg.get("require_complete", True)))
    except FileNotFoundError as e:       # inputs missing, or nothing to summarise in them
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
