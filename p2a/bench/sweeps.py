"""Which jobs of a benchmark sweep made their outputs, and which shards a merge lacks.

Two checks, both read from the files the jobs leave (no scheduler needed):

* **shards**: every ``cases.csv`` has its job's resolved ``config.yaml`` beside it. Jobs whose
  configs agree but for ``benchmark.shard.index`` form one group; a group is complete when
  it holds every index ``0 .. shard.count - 1``.
* **jobs**: a multirun's ``multirun.yaml`` holds the sweep's overrides, expanded here into
  its jobs as Hydra's basic sweeper does. A job with no ``cases.csv`` in the sweep failed (or
  was cancelled, or never ran): it is named by its number and overrides, with, for jobs sent
  through the submitit launcher, its SLURM job id, state (``sacct``, when there is one) and
  the last line of its error log. It is *resolved* when jobs with its overrides but for the
  shard index were found, and their groups are complete — a rerun of the missing shards,
  in the same or another sweep folder, merged with the first.

:func:`sweep_status` gives both; :func:`status_markdown` the report's section.
"""

from __future__ import annotations

import copy
import json
import os
import re
import shutil
import subprocess
import sys
import traceback
from pathlib import Path

try:
    from hydra.experimental.callback import Callback
except ImportError:  # pragma: no cover - hydra-core is a dependency
    Callback = object

SHARD_INDEX = "benchmark.shard.index"
#: config keys that may differ between the shards of one group
_PER_JOB = ("progress", "threads")


class SlurmJobStatus(Callback):
    """A Hydra callback (the apps' ``hydra.callbacks``): a job that raised, run by submitit
    on SLURM, exits with status 1 after printing its traceback, so that SLURM and ``sacct``
    record it as FAILED. (Hydra keeps a job's exception in its result, and submitit would
    then end the job as COMPLETED.) Elsewhere it does nothing."""

    def on_job_end(self, config, job_return, **kwargs) -> None:
        from hydra.core.utils import JobStatus

        if job_return.status != JobStatus.FAILED or os.environ.get("SUBMITIT_EXECUTOR") != "slurm":
            return
        exc = job_return._return_value
        traceback.print_exception(type(exc), exc, exc.__traceback__, file=sys.stderr)
        sys.stderr.flush()
        raise SystemExit(1)   # not an Exception: Hydra's callback runner lets it through


def _load_yaml(path: Path):
    from omegaconf import OmegaConf

    try:
        return OmegaConf.to_container(OmegaConf.load(path), resolve=False)
    except Exception:  # noqa: BLE001 - an unreadable file is treated as absent
        return None


def _overrides(job_dir: Path) -> list[str] | None:
    ov = _load_yaml(job_dir / ".hydra" / "overrides.yaml")
    return [str(o) for o in ov] if isinstance(ov, list) else None


def _key(overrides, drop_index: bool = False) -> tuple[str, ...]:
    return tuple(sorted(o for o in overrides
                        if not (drop_index and o.split("=", 1)[0].lstrip("+~") == SHARD_INDEX)))


def _method(job_dir: Path) -> str:
    try:
        with open(job_dir / "cases.csv") as fh:
            fh.readline()
            first = fh.readline()
        if first:
            return first.split(",", 1)[0]
    except OSError:
        pass
    try:
        return str(json.loads((job_dir / "method.json").read_text()).get("name", "?"))
    except (OSError, ValueError):
        return "?"


def expand_sweep(overrides: list[str]) -> list[list[str]]:
    """The jobs of a multirun, in job-number order, from its task overrides
    (``model=a,b x=1`` -> ``[["model=a", "x=1"], ["model=b", "x=1"]]``)."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parsed = OverridesParser.create().parse_overrides(list(overrides))
    return [job for batch in BasicSweeper.split_arguments(parsed, None) for job in batch]


def shard_groups(case_files) -> list[dict]:
    """The shard groups of the jobs that wrote ``case_files`` (see the module docstring):
    each ``{"method", "count", "found": {index: folder}, "missing": [...], "overrides"}``."""
    groups: dict[str, dict] = {}
    for f in map(Path, case_files):
        cfg = _load_yaml(f.parent / "config.yaml")
        if not isinstance(cfg, dict) or not isinstance(cfg.get("benchmark"), dict):
            continue
        shard = cfg["benchmark"].get("shard") or {}
        index, count = int(shard.get("index", 0)), int(shard.get("count", 1))
        rest = copy.deepcopy(cfg)
        rest["benchmark"].pop("shard", None)
        for k in _PER_JOB:
            rest.pop(k, None)
        key = json.dumps([count, rest], sort_keys=True, default=str)
        g = groups.setdefault(key, {"method": _method(f.parent), "count": count, "found": {},
                                    "overrides": _overrides(f.parent)})
        g["found"][index] = str(f.parent)
    out = []
    for g in groups.values():
        g["missing"] = sorted(set(range(g["count"])) - set(g["found"]))
        g["found"] = dict(sorted(g["found"].items()))
        out.append(g)
    return sorted(out, key=lambda g: (g["method"], g["count"]))


def _slurm(sweep: Path, num: int) -> dict:
    """The submitit folder of job ``num`` of a sweep sent through the submitit launcher
    (``.submitit/<array id>_<num>``): its SLURM id, state and last error line."""
    folders = sorted((p for p in (sweep / ".submitit").glob(f"*_{num}") if p.is_dir()),
                     key=lambda p: p.stat().st_mtime)
    if not folders:
        return {}
    folder = folders[-1]
    info = {"slurm_job": folder.name}
    err = sorted(folder.glob("*_log.err"))
    if err:
        lines = [ln.strip() for ln in err[-1].read_text(errors="replace").splitlines() if ln.strip()]
        # the Python exception if there is one, else the scheduler's last word
        errors = [ln for ln in lines if re.match(r"[\w.]+(Error|Exception)\b", ln)] or lines
        if errors:
            info["last_error"] = errors[-1][:300]
        info["log"] = str(err[-1])
    if shutil.which("sacct"):
        try:
            res = subprocess.run(["sacct", "-n", "-P", "-X", "-j", folder.name, "-o", "State"],
                                 capture_output=True, text=True, timeout=20)
            state = res.stdout.split()
            if res.returncode == 0 and state:
                info["state"] = state[0]
        except (OSError, subprocess.SubprocessError):
            pass
    return info


def sweep_jobs(roots, output: str = "cases.csv") -> list[dict]:
    """Every job of every multirun under ``roots``: ``{"sweep", "num", "overrides", "status"}``
    with status ``done`` (its ``output`` file, ``cases.csv`` for the benchmark, is there),
    ``started`` (its folder is, without it) or ``no output``; the failed ones with their
    SLURM details."""
    sweeps = set()
    for root in map(Path, roots):
        if root.is_dir():
            here = [root / "multirun.yaml"] if (root / "multirun.yaml").is_file() else []
            sweeps.update(p.parent.resolve() for p in [*here, *root.rglob("multirun.yaml")])
    jobs = []
    for sweep in sorted(sweeps):
        mr = _load_yaml(sweep / "multirun.yaml")
        try:
            task = [str(o) for o in mr["hydra"]["overrides"]["task"]]
            expected = expand_sweep(task)
        except Exception:  # noqa: BLE001 - not a sweep this can expand
            continue
        launcher = [o for o in (mr["hydra"]["overrides"].get("hydra") or [])
                    if str(o).startswith(("hydra/launcher=", "hydra.launcher."))]
        dirs: dict[tuple, list[Path]] = {}
        for ov in sweep.rglob(".hydra/overrides.yaml"):
            job_dir = ov.parent.parent
            o = _overrides(job_dir)
            if o is not None:
                dirs.setdefault(_key(o), []).append(job_dir)
        for num, job in enumerate(expected):
            found = dirs.get(_key(job), [])
            done = [d for d in found if (d / output).is_file()]
            entry = {"sweep": str(sweep), "num": num, "overrides": job, "launcher": launcher,
                     "status": "done" if done else "started" if found else "no output"}
            if done:
                entry["folder"] = str(done[0])
            else:
                if found:
                    entry["folder"] = str(found[0])
                entry.update(_slurm(sweep, num))
            jobs.append(entry)
    return jobs


def sweep_status(roots, case_files, output: str = "cases.csv",
                 app: str = "experiments.benchmark") -> dict:
    """Shard groups, jobs, and whether the merge is complete (see the module docstring).
    ``output``: the file a finished job leaves (``metrics.json`` for a takeover sweep);
    ``app``: the module the rerun commands run."""
    groups = shard_groups(case_files)
    jobs = sweep_jobs(roots, output)
    # done jobs by their overrides without the shard index -> the groups they belong to
    by_key: dict[tuple, list[dict]] = {}
    for g in groups:
        for folder in g["found"].values():
            o = _overrides(Path(folder))
            if o is not None:
                by_key.setdefault(_key(o, drop_index=True), []).append(g)
    failed, orphans = [], []
    for j in jobs:
        if j["status"] == "done":
            continue
        mates = by_key.get(_key(j["overrides"], drop_index=True), [])
        j["resolved"] = bool(mates) and all(not g["missing"] for g in mates)
        failed.append(j)
        if not mates:
            orphans.append(j)
    complete = all(not g["missing"] for g in groups) and all(j["resolved"] for j in failed)
    return {"complete": complete, "groups": groups, "jobs": jobs, "failed": failed,
            "rerun": rerun_commands(groups, orphans, app)}


def rerun_commands(groups: list[dict], orphans: list[dict] = (),
                   app: str = "experiments.benchmark") -> list[str]:
    """One command per incomplete group (its jobs' overrides with only the missing shard
    indices), and one per failed job none of whose shards was found (its own overrides)."""
    cmds = []
    for g in groups:
        if not g["missing"] or g["overrides"] is None:
            continue
        launcher = _launcher_overrides(Path(next(iter(g["found"].values()))))
        task = [o for o in g["overrides"] if o.split("=", 1)[0].lstrip("+~") != SHARD_INDEX]
        task.append(f"{SHARD_INDEX}={','.join(map(str, g['missing']))}")
        cmds.append(" ".join(["python -m", app, "-m", *launcher, *task]))
    for j in orphans:
        cmds.append(" ".join(["python -m", app, "-m", *j["launcher"], *j["overrides"]]))
    return cmds


def _launcher_overrides(job_dir: Path) -> list[str]:
    """The job's ``hydra/launcher`` and ``hydra.launcher.*`` overrides."""
    h = _load_yaml(job_dir / ".hydra" / "hydra.yaml")
    try:
        ov = [str(o) for o in h["hydra"]["overrides"]["hydra"]]
    except (TypeError, KeyError):
        return []
    return [o for o in ov if o.startswith(("hydra/launcher=", "hydra.launcher."))]


def status_markdown(status: dict) -> str:
    """The report's section on jobs and shards (empty when there is nothing to say)."""
    groups, failed = status["groups"], status["failed"]
    sharded = [g for g in groups if g["count"] > 1]
    if not sharded and not failed and not status["jobs"]:
        return ""
    lines = ["## Jobs and shards", ""]
    lines.append("**Complete**: every shard and every job of the inputs has its results."
                 if status["complete"] else
                 "**INCOMPLETE**: the tables below lack the results of the jobs and shards "
                 "listed here.")
    lines.append("")
    if status["jobs"]:
        done = sum(j["status"] == "done" for j in status["jobs"])
        lines.append(f"Jobs: {done} of {len(status['jobs'])} wrote their results.")
        lines.append("")
    if failed:
        lines += ["| sweep | job | overrides | SLURM job | state | last error | rerun since |",
                  "|---|---|---|---|---|---|---|"]
        for j in failed:
            lines.append(
                f"| {Path(j['sweep']).name} | {j['num']} | `{' '.join(j['overrides'])}` | "
                f"{j.get('slurm_job', '–')} | {j.get('state', j['status'])} | "
                f"{j.get('last_error', '–').replace('|', '/')} | "
                f"{'yes' if j['resolved'] else '**no**'} |")
        lines.append("")
    if sharded:
        lines += ["| method | shards | found | missing |", "|---|---|---|---|"]
        for g in sharded:
            lines.append(f"| {g['method']} | {g['count']} | {list(g['found'])} | "
                         f"{g['missing'] or '–'} |")
        lines.append("")
    if status["rerun"]:
        lines += ["Rerun only the missing shards (into a new sweep folder), then summarise "
                  "this sweep's folder and the new one together:", "", "```bash",
                  *status["rerun"], "```", ""]
    return "\n".join(lines)


__all__ = ["SlurmJobStatus", "expand_sweep", "shard_groups", "sweep_jobs", "sweep_status", "rerun_commands",
           "status_markdown"]
