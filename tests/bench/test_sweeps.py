"""p2a.bench.sweeps on a sweep folder laid out as Hydra and submitit leave one: the jobs
without results are named, missing shards found, and a rerun of them completes the merge."""

import json

import yaml

from p2a.bench.sweeps import expand_sweep, status_markdown, sweep_status

TASK = ["model=a,b", "benchmark.shard.count=2", "benchmark.shard.index=0,1"]


def _job(sweep, num, overrides, done=True):
    d = sweep / f"{num}_job"
    (d / ".hydra").mkdir(parents=True)
    (d / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump(overrides))
    (d / ".hydra" / "hydra.yaml").write_text(yaml.safe_dump(
        {"hydra": {"overrides": {"hydra": ["hydra/launcher=slurm", "hydra.mode=MULTIRUN"]}}}))
    ov = dict(o.split("=", 1) for o in overrides)
    cfg = {"model": {"name": ov["model"]}, "progress": False,
           "benchmark": {"shapes": "all", "shard": {"index": int(ov["benchmark.shard.index"]),
                                                    "count": int(ov["benchmark.shard.count"])}}}
    (d / "config.yaml").write_text(yaml.safe_dump(cfg))
    if done:
        (d / "cases.csv").write_text(f"method,case_id\n{ov['model']},c{num}\n")
    return d


def _sweep(root, task, failed=()):
    root.mkdir(parents=True)
    (root / "multirun.yaml").write_text(yaml.safe_dump(
        {"hydra": {"overrides": {"task": task, "hydra": ["hydra/launcher=slurm"]}}}))
    jobs = expand_sweep(task)
    for num, job in enumerate(jobs):
        _job(root, num, job, done=num not in failed)
    return jobs


def test_expand_sweep_orders_jobs_as_hydra_numbers_them():
    assert expand_sweep(TASK) == [
        ["model=a", "benchmark.shard.count=2", "benchmark.shard.index=0"],
        ["model=a", "benchmark.shard.count=2", "benchmark.shard.index=1"],
        ["model=b", "benchmark.shard.count=2", "benchmark.shard.index=0"],
        ["model=b", "benchmark.shard.count=2", "benchmark.shard.index=1"]]


def test_a_whole_sweep_is_complete(tmp_path):
    _sweep(tmp_path / "s", TASK)
    st = sweep_status([tmp_path / "s"], sorted((tmp_path / "s").rglob("cases.csv")))
    assert st["complete"] and not st["failed"] and st["rerun"] == []
    assert [(g["method"], g["count"], list(g["found"])) for g in st["groups"]] == \
        [("a", 2, [0, 1]), ("b", 2, [0, 1])]


def test_a_failed_job_is_named_and_its_shard_rerun_completes_the_merge(tmp_path):
    first = tmp_path / "first"
    _sweep(first, TASK, failed={3})
    # submitit's folder for job 3 and its error log
    sub = first / ".submitit" / "41_3"
    sub.mkdir(parents=True)
    (sub / "41_3_0_log.err").write_text("Traceback ...\nValueError: bad value\n"
                                        "srun: error: vm: task 0: Exited with exit code 1\n")
    st = sweep_status([first], sorted(first.rglob("cases.csv")))
    assert not st["complete"]
    (job,) = st["failed"]
    assert job["num"] == 3 and job["status"] == "started" and job["slurm_job"] == "41_3"
    assert job["last_error"] == "ValueError: bad value" and not job["resolved"]
    assert [g["missing"] for g in st["groups"]] == [[], [1]]
    (cmd,) = st["rerun"]
    assert cmd == ("python -m experiments.benchmark -m hydra/launcher=slurm model=b "
                   "benchmark.shard.count=2 benchmark.shard.index=1")
    md = status_markdown(st)
    assert "INCOMPLETE" in md and "41_3" in md and cmd in md
    # the rerun, in its own folder, merged with the first
    rerun = tmp_path / "rerun"
    _sweep(rerun, cmd.split()[5:])
    roots = [first, rerun]
    st = sweep_status(roots, sorted(p for r in roots for p in r.rglob("cases.csv")))
    assert st["complete"] and st["failed"][0]["resolved"]
    json.dumps(st)   # jobs.json


def test_a_job_with_no_shard_found_is_not_resolved(tmp_path):
    task = ["model=a,zzz", "benchmark.shard.count=1", "benchmark.shard.index=0"]
    _sweep(tmp_path / "s", task, failed={1})
    st = sweep_status([tmp_path / "s"], sorted((tmp_path / "s").rglob("cases.csv")))
    assert not st["complete"] and st["failed"][0]["overrides"][0] == "model=zzz"
    assert st["rerun"] == ["python -m experiments.benchmark -m hydra/launcher=slurm model=zzz "
                           "benchmark.shard.count=1 benchmark.shard.index=0"]
