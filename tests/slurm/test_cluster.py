"""The cluster path on a real (one-node) SLURM: scripts/local-slurm's cluster, sweeps sent
through hydra/launcher=slurm, their states in sacct, the merge by experiments.summarise
against the same sweep run locally, failed and cancelled jobs, and stopping the cluster.

CI (.ci/run) starts the cluster before the suite. Elsewhere the test starts it when it can
(as root, with the packages already installed) and is skipped, saying why, when it cannot;
with CI=true it fails instead.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slurm

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "local-slurm"
DIR = Path(os.environ.get("P2A_SLURM_DIR", ROOT / ".slurm")).resolve()
CONF = DIR / "etc" / "slurm.conf"
IN_CI = os.environ.get("CI", "").lower() == "true"
DAEMONS = ("munged", "mariadbd", "slurmdbd", "slurmctld", "slurmd")

SHAPES = "benchmark.shapes=[Angle,Line,CShape,GShape]"
SMALL = [SHAPES, "benchmark.max_targets=1", "benchmark.fractions=[0.3]", "benchmark.jitter=[0.0]",
         "classify.enabled=false", "progress=false"]
SLURM = ["hydra/launcher=slurm", "hydra.launcher.cpus_per_task=1", "hydra.launcher.mem_gb=1",
         "hydra.launcher.timeout_min=10"]
COMPARED = ("shape_error", "steps", "stop_reason", "E", "endpoint_error", "error")


def _env():
    return dict(os.environ, SLURM_CONF=str(CONF), MPLBACKEND="Agg", OMP_NUM_THREADS="1",
                PATH=os.environ.get("PATH", "") + ":/usr/sbin:/sbin")


def _script(cmd, timeout=300, **env):
    return subprocess.run([str(SCRIPT), cmd], env={**_env(), **env}, capture_output=True,
                          text=True, timeout=timeout)


def _app(args, timeout=240, check=True):
    proc = subprocess.run([sys.executable, "-m", *args], cwd=ROOT, env=_env(), capture_output=True,
                          text=True, timeout=timeout)
    if check:
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def _out(args, timeout=30):
    return subprocess.run(args, env=_env(), capture_output=True, text=True, timeout=timeout,
                          check=True).stdout


@pytest.fixture(scope="module")
def cluster():
    was_up = _script("status").returncode == 0
    started = None
    if not was_up:
        # in CI the cluster is .ci/run's to start (and install); elsewhere install nothing
        started = _script("start", **({} if IN_CI else {"P2A_SLURM_NO_INSTALL": "1"}))
        if started.returncode != 0:
            _script("stop")   # what a failed start left running
            why = (started.stderr.strip().splitlines() or ["no output"])[-1]
            msg = f"the local SLURM cluster could not be started: {why}"
            if IN_CI:
                pytest.fail(msg)
            pytest.skip(msg)
    yield {"was_up": was_up}
    if started is not None or not was_up:
        _script("stop")


def _job_ids(sweep: Path) -> dict[int, str]:
    """SLURM job id of each job number of a sweep sent through submitit."""
    return {int(p.name.rsplit("_", 1)[1]): p.name for p in (sweep / ".submitit").glob("*_*")
            if p.is_dir() and p.name.rsplit("_", 1)[1].isdigit()}


def _states(ids, timeout=60) -> dict[str, str]:
    """Each job's final state in the accounting; slurmdbd records a job a moment after it
    leaves the queue, so ask again until every job has one (or ``timeout`` s have passed)."""
    ids = list(ids)
    t0 = time.monotonic()
    while True:
        out = _out(["sacct", "-n", "-P", "-X", "-j", ",".join(ids), "-o", "JobID,State"])
        states = dict(line.split("|", 1) for line in out.splitlines() if line)
        settled = all(states.get(i, "PENDING").split()[0] not in ("PENDING", "RUNNING", "REQUEUED")
                      for i in ids)
        if settled or time.monotonic() - t0 > timeout:
            return states
        time.sleep(1)


def _wait_idle(ids, timeout=120):
    """Until none of ``ids`` is pending or running."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if not _out(["squeue", "-h", "-j", ",".join(ids), "-o", "%i"]).strip():
            return
        time.sleep(1)
    raise AssertionError(f"jobs {ids} still queued after {timeout}s")


def _cases(path: Path) -> dict[tuple, dict]:
    with open(path, newline="") as fh:
        return {(r["method"], r["case_id"]): {k: r[k] for k in COMPARED} for r in csv.DictReader(fh)}


@pytest.fixture(scope="module")
def local(cluster, tmp_path_factory):
    """The sweep run locally without shards (started at once, side by side with the cluster's
    jobs); call it for the folder of its merged cases."""
    root = tmp_path_factory.mktemp("local")
    proc = subprocess.Popen(
        [sys.executable, "-m", "experiments.benchmark", "-m", "model=procrustes_replay,geogp",
         *SMALL, f"hydra.sweep.dir={root / 'sweep'}"], cwd=ROOT, env=_env(),
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    def merged() -> Path:
        if not (root / "merged" / "cases.csv").is_file():
            assert proc.wait(timeout=240) == 0, proc.stderr.read()[-3000:]
            _app(["experiments.summarise", f"inputs=[{root / 'sweep'}]",
                  f"hydra.run.dir={root / 'merged'}"])
        return root / "merged"

    yield merged
    if proc.poll() is None:
        proc.kill()
        proc.wait()


def test_sharded_sweep_on_slurm_equals_the_local_run(local, tmp_path):
    sweep = tmp_path / "sharded"
    _app(["experiments.benchmark", "-m", *SLURM, "model=procrustes_replay,geogp",
          "benchmark.shard.count=2", "benchmark.shard.index=0,1", *SMALL,
          f"hydra.sweep.dir={sweep}"])
    ids = _job_ids(sweep)
    assert sorted(ids) == [0, 1, 2, 3]
    _wait_idle(list(ids.values()))   # results are written just before a job ends
    assert set(_states(ids.values()).values()) == {"COMPLETED"}, _states(ids.values())
    _app(["experiments.summarise", f"inputs=[{sweep}]", f"hydra.run.dir={tmp_path / 'merged'}"])
    sharded, unsharded = _cases(tmp_path / "merged" / "cases.csv"), _cases(local() / "cases.csv")
    assert len(unsharded) == 8 and sharded.keys() == unsharded.keys()
    for key, row in unsharded.items():
        assert sharded[key] == row, key
    status = json.loads((tmp_path / "merged" / "jobs.json").read_text())
    assert status["complete"] and [g["missing"] for g in status["groups"]] == [[], []]


def test_failed_and_cancelled_jobs_are_named_and_only_they_rerun(local, tmp_path):
    sweep = tmp_path / "failing"
    # job 2 has a bad override (shard index 3 of 3); job 1 is cancelled while it runs
    overrides = ["model=procrustes_replay", "benchmark.shard.count=3", "benchmark.shard.index=0,1,3",
                 *SMALL]
    proc = subprocess.Popen([sys.executable, "-m", "experiments.benchmark", "-m", *SLURM, *overrides,
                             f"hydra.sweep.dir={sweep}"], cwd=ROOT, env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while 1 not in _job_ids(sweep):
        assert proc.poll() is None and time.monotonic() - t0 < 60, "the sweep was not submitted"
        time.sleep(0.2)
    ids = _job_ids(sweep)
    # cancel it running (a pending array task cancelled alone leaves no record in sacct)
    while _out(["squeue", "-h", "-j", ids[1], "-o", "%t"]).strip() != "R":
        assert time.monotonic() - t0 < 90, "job 1 did not start"
        time.sleep(0.2)
    _out(["scancel", ids[1]])
    assert proc.wait(timeout=180) != 0          # the launcher reports the failure ...
    _wait_idle(list(ids.values()))              # ... and the other jobs still finish
    states = _states(ids.values())
    assert states[ids[0]] == "COMPLETED"
    assert states[ids[1]].startswith("CANCELLED") and states[ids[2]] == "FAILED", states

    merged = tmp_path / "merged"
    res = _app(["experiments.summarise", f"inputs=[{sweep}]", f"hydra.run.dir={merged}"],
               check=False)
    assert res.returncode != 0                  # an incomplete merge never passes
    said = res.stdout + res.stderr
    assert "incomplete" in said and ids[1] in said and ids[2] in said
    status = json.loads((merged / "jobs.json").read_text())
    failed = {j["num"]: j for j in status["failed"]}
    assert sorted(failed) == [1, 2] and not status["complete"]
    assert failed[2]["state"] == "FAILED" and "shard index must be in [0, 3)" in failed[2]["last_error"]
    assert failed[1]["state"] == "CANCELLED" and failed[1]["slurm_job"] == ids[1]
    assert "benchmark.shard.index=3" in failed[2]["overrides"]
    report = (merged / "summary.md").read_text()
    assert "INCOMPLETE" in report and ids[1] in report and ids[2] in report
    (group,) = status["groups"]
    assert group["missing"] == [1, 2] and list(group["found"]) == ["0"]
    kept = _cases(merged / "cases.csv")         # job 0's cases are all there
    first = _cases(sweep / "0_procrustes_replay_shard0" / "cases.csv")
    assert first and all(kept[k] == v for k, v in first.items())

    # rerun only the missing shards, with the command the report gives
    (cmd,) = status["rerun"]
    args = cmd.split()
    assert args[:3] == ["python", "-m", "experiments.benchmark"]
    assert "benchmark.shard.index=1,2" in args and "hydra/launcher=slurm" in args
    rerun = tmp_path / "rerun"
    _app([*args[2:], f"hydra.sweep.dir={rerun}"])
    rerun_ids = list(_job_ids(rerun).values())
    assert len(rerun_ids) == 2, rerun_ids                # the two missing shards, nothing else
    _wait_idle(rerun_ids)
    assert set(_states(rerun_ids).values()) == {"COMPLETED"}, _states(rerun_ids)
    done = tmp_path / "done"
    _app(["experiments.summarise", f"inputs=[{sweep},{rerun}]", f"hydra.run.dir={done}"])
    status = json.loads((done / "jobs.json").read_text())
    assert status["complete"] and all(j["resolved"] for j in status["failed"])
    # the merge equals the unsharded run of the same cases
    unsharded = {k: v for k, v in _cases(local() / "cases.csv").items() if k[0] == "procrustes_replay"}
    assert len(unsharded) == 4 and _cases(done / "cases.csv") == unsharded


def _ours() -> list[str]:
    """Processes of this cluster: its daemons by pid file or by its folder on their command
    line, and anything carrying its marker."""
    found = []
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            env = (p / "environ").read_bytes().split(b"\0")
            cmd = (p / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            exe = os.path.basename(os.readlink(p / "exe"))
        except OSError:
            continue
        if f"P2A_LOCAL_SLURM={DIR}".encode() in env or (
                str(DIR) in cmd and exe.startswith(DAEMONS)):
            found.append(f"{p.name}: {cmd[:120]}")
    return found


def test_stop_leaves_nothing_running(cluster):
    if os.geteuid() != 0:
        msg = "stopping the cluster's daemons (they run as root) needs root"
        if IN_CI:
            pytest.fail(msg)
        pytest.skip(msg)
    pids = [int(p.read_text()) for p in (DIR / "run").glob("*.pid")]
    assert len(pids) == len(DAEMONS) and _ours()
    stop = _script("stop")
    assert stop.returncode == 0, stop.stderr
    time.sleep(0.5)
    assert [p for p in pids if Path(f"/proc/{p}").exists()] == []
    assert _ours() == []
    assert _script("status").returncode != 0
    if cluster["was_up"] and not IN_CI:   # leave a developer's cluster as it was
        assert _script("start").returncode == 0
